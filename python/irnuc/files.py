# SPDX-License-Identifier: Apache-2.0
"""irnuc.correct_file: the ``irnuc correct`` run, file to file, from Python (same flags, same code).

The C++ job behind the CLI command (its flag parser, reader -> corrector -> writer pipeline and
atomic outputs) runs in this process with the GIL released, so the output equals
``irnuc correct`` bit for bit and memory stays a few frames whatever the sequence length.
"""

import os

import numpy as np

from . import _irnuc

__all__ = ["correct_file", "flags_from_params"]


def _flag_value(v):
    if isinstance(v, (bool, np.bool_)):
        return "1" if v else "0"
    if isinstance(v, (tuple, list)):
        return ",".join(str(int(e)) for e in v)
    if isinstance(v, float):
        return repr(v)  # shortest round-trip text: the CLI parses back the same double
    return str(v)


def flags_from_params(method=None, **params):
    """``irnuc correct`` flags for a method and keyword arguments (snake_case, as Corrector).

    mask=21 gives ["--mask", "21"], destripe_rows=True ["--destripe-rows", "1"], probe=(3, 4)
    ["--probe", "3,4"], allow_gaps=True ["--allow-gaps=1"]; calibration, out_dtype, width,
    height, dtype, endian, file_header, frame_header, codec, display, allow_gaps and
    start_at_range are correct's other flags. None values are left out.
    """
    out = []
    if method is not None:
        out += ["--method", str(method)]
    for k, v in params.items():
        if v is None:
            continue
        if k in ("allow_gaps", "start_at_range"):  # switches: no separate value
            out.append("--" + k.replace("_", "-") + "=" + _flag_value(bool(v)))
            continue
        out += ["--" + k.replace("_", "-"), _flag_value(v)]
    return out


def correct_file(input, output, method=None, *, stats=None, meta=None, flags=(), **params):
    """Corrects the sequence file `input` into `output`, exactly as ``irnuc correct``.

    input, output: paths in any format the CLI reads / writes ("-" for stdin/stdout too).
    method, **params: as irnuc.Corrector (snake_case), plus correct's other flags as keywords
        (calibration, probe=(x, y), out_dtype, width/height/dtype/endian/file_header/
        frame_header for raw input, codec, display, allow_gaps=True to read a video on past
        missing frames with a RuntimeWarning); flags: more of correct's flags as a list.
    stats, meta: paths of the per-frame CSV and the JSON of the run (--stats, --meta).
    Returns {frames, width, height, seconds, correct_seconds, mpix_per_s, params, warnings}
    (params: the effective ones, kebab-case; warnings: what allow_gaps read past). Raises
    ValueError for bad flags or parameters, irnuc.DataError / IoError for bad data; no output
    appears unless the whole run succeeded.
    """
    args = [os.fspath(input), "-o", os.fspath(output)]
    if stats is not None:
        args += ["--stats", os.fspath(stats)]
    if meta is not None:
        args += ["--meta", os.fspath(meta)]
    args += [str(f) for f in flags] + flags_from_params(method, **params)
    return _irnuc._correct_file(args)
