# SPDX-License-Identifier: Apache-2.0
"""The report's command line, `python -m irnuc.report` (what `irnuc report` and `irnuc demo` run).

From Python the report is the function ``irnuc.report(raw, corrected, stats, ...)``, implemented
in irnuc.report_figures; this module is only run, never imported: importing it would replace
that function by a module of the same name, so it refuses.
"""

import sys

if __name__ != "__main__":
    raise ImportError("irnuc.report is a function (call irnuc.report(raw, corrected, stats, ...)) "
                      "and `python -m irnuc.report` its command line; the module is "
                      "irnuc.report_figures")

from irnuc.report_figures import main  # noqa: E402

sys.exit(main())
