"""The real-face rounds of `quality.real_faces` on their own: gmsh's measure, meshc's solve
and the bridge's apply replaced by stand-ins, so the paths a corpus part does not reach are
exercised too: a solve without an assignment keeps the answer before it, a face still below the
bar after every round is kept and named, and the rounds are bounded.

Needs the `gmsh` package (imported by the bridge), not meshc.
"""

import os
import sys
import unittest
from dataclasses import dataclass
from types import SimpleNamespace
from unittest import mock

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from meshc_gmsh import quality  # noqa: E402


@dataclass
class Mapped:
    surface: int


def face(tag, corners, auto="map corners score 1.0 <= 5", scheme="map"):
    return {"name": f"s{tag}", "scheme": scheme, "auto": auto,
            "corners": [{"vertex": v} for v in corners] if corners else []}


class Rounds(unittest.TestCase):
    def setUp(self):
        self.conv = SimpleNamespace(pieces={}, forced={}, render=lambda: "")
        self.solves = []

    def run_rounds(self, answer, real, solve):
        """`real(answer)`: face tag -> minSJ of the mapped faces; `solve(avoid)`: an answer or
        None."""
        state = {"answer": answer}

        def measure(conv, mapped):
            got = real(state["answer"])
            return {m.surface: got[m.surface] for m in mapped}

        def solve_again(avoid):
            self.solves.append(list(avoid))
            new = solve(avoid)
            return (new, None) if new is not None else (None, "error[E0501]: no assignment")

        def apply(new):
            state["answer"] = new
            return [Mapped(int(f["name"][1:])) for f in new["surfaces"] if f["scheme"] == "map"]

        mapped = [Mapped(int(f["name"][1:])) for f in answer["surfaces"] if f["scheme"] == "map"]
        with mock.patch.object(quality, "measure", measure):
            return quality.real_faces(self.conv, answer, mapped, solve_again, apply)

    def test_a_bad_map_takes_the_next_corners_and_a_good_one_stays(self):
        first = {"surfaces": [face(1, ["a", "b", "c", "d"]), face(2, ["e", "f", "g", "h"])]}
        second = {"surfaces": [face(1, ["a", "b", "c", "x"]), face(2, ["e", "f", "g", "h"])]}
        real = lambda ans: {1: 0.05 if ans is first else 0.8, 2: 0.9}
        out = self.run_rounds(first, real, lambda avoid: second)
        self.assertEqual(self.solves, [["s1=a,b,c,d"]])
        self.assertIs(out.answer, second)
        self.assertEqual(list(out.changes), [1])
        c = out.changes[1]
        self.assertEqual((c.tried, c.scheme, c.corners), ([(["a", "b", "c", "d"], 0.05)], "map", ["a", "b", "c", "x"]))
        self.assertEqual((out.kept, out.also, out.avoid), ({}, {}, ["s1=a,b,c,d"]))

    def test_no_assignment_keeps_the_answer_before_and_names_the_face(self):
        first = {"surfaces": [face(1, ["a", "b", "c", "d"])]}
        out = self.run_rounds(first, lambda ans: {1: 0.1}, lambda avoid: None)
        self.assertIs(out.answer, first)
        self.assertEqual(out.changes, {})
        self.assertEqual(out.avoid, [])
        self.assertIn("no assignment", out.kept[1][1])
        self.assertEqual(out.kept[1][0], 0.1)

    def test_the_rounds_are_bounded_and_a_face_still_below_is_kept(self):
        # A stand-in meshc that maps the face on new corners however often it is asked.
        answers = [{"surfaces": [face(1, ["a", "b", "c", f"x{k}"])]} for k in range(10)]
        out = self.run_rounds(answers[0], lambda ans: {1: 0.01}, lambda avoid: answers[len(avoid)])
        self.assertEqual(len(self.solves), quality.MAX_ROUNDS)
        self.assertEqual(len(out.changes[1].tried), quality.MAX_ROUNDS)
        self.assertIn(f"after {quality.MAX_ROUNDS} rounds", out.kept[1][1])

    def test_a_face_that_changes_with_the_counts_is_reported_too(self):
        first = {"surfaces": [face(1, ["a", "b", "c", "d"]), face(2, ["e", "f", "g", "h"])]}
        second = {"surfaces": [face(1, None, scheme="pave"), face(2, None, scheme="submap", auto="... : submap")]}
        out = self.run_rounds(first, lambda ans: {1: 0.1, 2: 0.9}, lambda avoid: second)
        self.assertEqual(out.changes[1].scheme, "pave")
        self.assertEqual(out.also, {2: (("map", ["e", "f", "g", "h"]), ("submap", None), "... : submap")})
        lines = quality.also_lines(out.also)
        self.assertEqual(len(lines), 1)
        self.assertTrue(lines[0].startswith("surface 2: map on e f g h in meshc's first answer, now submap"), lines[0])

    def test_explicit_maps_and_node_corners_are_not_given_back(self):
        first = {"surfaces": [face(1, ["a", "b", "c", "d"], auto=None),
                              {"name": "s2", "scheme": "map", "auto": "x",
                               "corners": [{"curve": "c1", "node": k} for k in range(4)]}]}
        out = self.run_rounds(first, lambda ans: {1: 0.1, 2: 0.0}, lambda avoid: self.fail("solved again"))
        self.assertEqual(self.solves, [])
        self.assertIn("explicit map", out.kept[1][1])
        self.assertIn("mesh nodes", out.kept[2][1])

    def test_a_pinned_map_below_the_bar_is_auto_again_with_its_corners_given_up(self):
        # Face 1 is pinned from (u, v): an explicit map in meshc's answer (no `auto`), held to
        # the rule all the same; written without its pins for the solve that gives it up.
        self.conv.forced = {1: [1, 2, 3, 4], 2: [5, 6, 7, 8]}
        texts = []
        self.conv.render = lambda: texts.append(dict(self.conv.forced)) or "text"
        first = {"surfaces": [face(1, ["p1", "p2", "p3", "p4"], auto=None), face(2, ["p5", "p6", "p7", "p8"], auto=None)]}
        second = {"surfaces": [face(1, None, scheme="pave", auto="...: pave"), face(2, ["p5", "p6", "p7", "p8"], auto=None)]}
        out = self.run_rounds(first, lambda ans: {1: 0.1 if ans is first else 0.9, 2: 0.9}, lambda avoid: second)
        self.assertEqual(self.solves, [["s1=p1,p2,p3,p4"]])
        self.assertEqual(texts, [{2: [5, 6, 7, 8]}])
        self.assertEqual(self.conv.forced, {2: [5, 6, 7, 8]})
        c = out.changes[1]
        self.assertEqual((c.forced, c.tried, c.scheme), (True, [(["p1", "p2", "p3", "p4"], 0.1)], "pave"))
        self.assertEqual(out.kept, {})
        line, = quality.change_lines(out.changes, {})
        self.assertIn("map on p1 p2 p3 p4 (pinned from its (u, v) parametrization) gmsh minSJ 0.100", line)

    def test_a_pinned_map_given_up_without_an_assignment_stays_pinned(self):
        self.conv.forced = {1: [1, 2, 3, 4]}
        self.conv.text = "pinned"
        self.conv.render = lambda: "pinned" if self.conv.forced else "unpinned"
        first = {"surfaces": [face(1, ["p1", "p2", "p3", "p4"], auto=None)]}
        out = self.run_rounds(first, lambda ans: {1: 0.1}, lambda avoid: None)
        self.assertIs(out.answer, first)
        self.assertEqual((self.conv.forced, self.conv.text), ({1: [1, 2, 3, 4]}, "pinned"))
        self.assertIn("no assignment", out.kept[1][1])
        self.assertEqual(out.changes, {})


if __name__ == "__main__":
    unittest.main()
