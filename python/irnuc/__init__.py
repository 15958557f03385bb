# SPDX-License-Identifier: Apache-2.0
"""irnuc: scene-based nonuniformity correction of infrared image sequences, over NumPy.

The C++ library (Sobarzo & Torres' per-pixel Kalman filter and its rivals, the simulator, the
metrics and the sequence I/O) bound with pybind11; frames are NumPy arrays viewed in place.

    import irnuc
    raw, truth = irnuc.simulate(frames=300, size=(128, 128), seed=1)
    corrected, stats = irnuc.correct(raw, "kalman", mask=21)
    print(irnuc.metrics.rmse(truth, corrected)[-1])
    irnuc.report(raw, corrected, stats, truth=truth, out_dir="report")

Many sequences or giant frames on a Dask cluster: ``import irnuc.dask`` (correct_files,
correct_array; docs/dask.md). See docs/python.md for the whole API.
"""

try:
    from . import _irnuc
except ImportError as e:  # pragma: no cover - only without a built extension
    raise ImportError(
        "the irnuc C++ extension (irnuc._irnuc) is not built or not importable: build it with "
        "`cmake --build build --target _irnuc` and put build/python on PYTHONPATH "
        f"({e})") from e

from ._irnuc import (  # noqa: F401  (re-exported API)
    Corrector,
    DataError,
    IoError,
    Reader,
    calibrate,
    correct,
    has_video,
    load_calibration,
    methods,
    open,
    read,
    read_image,
    save_calibration,
    simulate,
    write,
)
from . import metrics  # noqa: F401
from .metrics import metric_table  # noqa: F401
from .files import correct_file  # noqa: F401
from .report_figures import report  # noqa: F401  (matplotlib is imported at the first call)

__version__ = _irnuc.__version__
# The exception classes are created in the extension; show them where users import them from.
for _cls in (Corrector, DataError, IoError, Reader):
    _cls.__module__ = __name__
del _cls

__all__ = [
    "Corrector", "DataError", "IoError", "Reader", "calibrate", "correct", "correct_file",
    "has_video", "load_calibration", "metric_table", "methods", "metrics", "open", "read", "read_image", "report", "save_calibration", "simulate",
    "write",
]

