#!/usr/bin/env python3
"""Solve an LP or MPS file with HiGHS (highspy) and print the result as JSON.

Usage: highs_solve.py FILE.lp|FILE.mps

Prints, as the last line of stdout, {"status": ..., "objective": ..., "values": {column: value}}.
The MIP gaps are set to 0 so the optimum is proven, not just within HiGHS's default 0.01 %.
Exits 0 when HiGHS ran (whatever the model status), 2 when the file could not be read.
"""
import json
import sys

import highspy


def main() -> int:
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("mip_rel_gap", 0.0)
    h.setOptionValue("mip_abs_gap", 0.0)
    h.setOptionValue("threads", 1)
    if h.readModel(sys.argv[1]) not in (highspy.HighsStatus.kOk, highspy.HighsStatus.kWarning):
        print(f"HiGHS could not read {sys.argv[1]}", file=sys.stderr)
        return 2
    h.run()
    status = h.modelStatusToString(h.getModelStatus())
    lp = h.getLp()
    names = [lp.col_names_[i] for i in range(lp.num_col_)]
    result = {"status": status, "objective": None, "values": {}}
    if h.getModelStatus() == highspy.HighsModelStatus.kOptimal:
        values = h.getSolution().col_value
        result["objective"] = h.getInfo().objective_function_value
        result["values"] = {n: v for n, v in zip(names, values)}
    # One line, last: highspy prints a banner on stdout when it starts.
    print(json.dumps(result, sort_keys=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
