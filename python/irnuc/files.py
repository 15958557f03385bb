# SPDX-License-Identifier: Apache-2.0
"""irnuc.correct_file: the ``irnuc correct`` run, file to file, from Python (same options, same code).

The C++ job behind the CLI command (its method/parameter/state resolver, reader -> corrector ->
writer pipeline and atomic outputs) runs in this process with the GIL released, so the output equals
``irnuc correct`` bit for bit and memory stays a few frames whatever the sequence length.
"""

import os

import numpy as np

from . import _irnuc

__all__ = ["correct_file", "flags_from_params", "keywords_from_flags"]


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


#: correct's flags that take no value (``--allow-gaps``, or ``--allow-gaps=0/1``).
_SWITCHES = ("allow_gaps", "start_at_range")


def _value(text):
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    return text


def keywords_from_flags(flags):
    """correct's flags as correct_file's keywords: ["--mask", "21", "--frames=0:9",
    "--allow-gaps"] gives {"mask": 21, "frames": "0:9", "allow_gaps": 1}. Only the spelling
    changes (numbers become int/float, other values stay text): the keywords are checked where
    the job is built, as every other keyword is.
    """
    flags = [str(f) for f in flags]
    out = {}
    i = 0
    while i < len(flags):
        name, eq, value = flags[i].partition("=")
        key = name[2:].replace("-", "_")
        if not name.startswith("--") or not key:
            raise ValueError(f"irnuc correct: expected --NAME VALUE, got {flags[i]!r} in {flags!r}")
        if not eq:
            if key in _SWITCHES:
                value = "1"
            elif i + 1 >= len(flags):
                raise ValueError(f"irnuc correct: {name} needs a value")
            else:
                i += 1
                value = flags[i]
        out[key] = _value(value)
        i += 1
    return out


def correct_file(input, output, method=None, *, stats=None, meta=None, flags=(), **params):
    """Corrects the sequence file `input` into `output`, exactly as ``irnuc correct``.

    input, output: paths in any format the CLI reads / writes ("-" for stdin/stdout too).
    method, **params: as irnuc.Corrector (snake_case), plus correct's other flags as keywords
        (calibration, probe=(x, y), out_dtype, frames="A:B", state_in, state_out, width/height/
        dtype/endian/file_header/frame_header for raw input, codec, display, allow_gaps=True to
        read a video on past missing frames with a RuntimeWarning); flags: more of correct's
        flags as a list (the keywords win where both name one).
    stats, meta: paths of the per-frame CSV and the JSON of the run (--stats, --meta).
    Returns {frames, width, height, seconds, setup_seconds, correct_seconds, mpix_per_s, method,
    params, warnings} (seconds: the whole run, the method's set-up included; method: the one
    that ran, a state's when none was given; params: the effective ones, kebab-case; warnings:
    what allow_gaps read past). Raises ValueError for bad options or
    parameters, irnuc.DataError / IoError for bad data; no output appears unless the whole run
    succeeded.
    """
    kw = keywords_from_flags(flags)
    kw.update({k: v for k, v in params.items() if v is not None})
    if method is not None:
        kw["method"] = method
    if stats is not None:
        kw["stats"] = os.fspath(stats)
    if meta is not None:
        kw["meta"] = os.fspath(meta)
    return _irnuc._correct_file(os.fspath(input), os.fspath(output), **kw)
