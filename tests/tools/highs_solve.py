#!/usr/bin/env python3
"""Solve an LP or MPS file with the real HiGHS solver (highspy) and print the result as JSON.

Usage: highs_solve.py FILE.lp|FILE.mps

Output: {"status": "<HiGHS model status>", "objective": x, "values": {column name: value}}
"""
import json
import sys

import highspy


def main(path):
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    status = h.readModel(path)
    if status != highspy.HighsStatus.kOk and status != highspy.HighsStatus.kWarning:
        json.dump({"status": "read_error", "objective": None, "values": {}}, sys.stdout)
        print()
        return
    h.run()
    model_status = h.modelStatusToString(h.getModelStatus())
    values = {}
    if h.getModelStatus() == highspy.HighsModelStatus.kOptimal:
        sol = h.getSolution()
        lp = h.getLp()
        for i, name in enumerate(lp.col_names_):
            values[name] = sol.col_value[i]
    info = h.getInfo()
    json.dump(
        {"status": model_status, "objective": info.objective_function_value, "values": values},
        sys.stdout,
        indent=1,
        sort_keys=True,
    )
    print()


if __name__ == "__main__":
    main(sys.argv[1])
