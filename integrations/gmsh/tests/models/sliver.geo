// A thin sliver (two long curves meeting at a 7-degree tip, one short curve) beside a plate.
Point(1) = {10, 0, 0, 0.5};
Point(2) = {0, -0.6, 0, 0.5};
Point(3) = {0, 0.6, 0, 0.5};
Point(4) = {-3, -0.6, 0, 0.5};
Point(5) = {-3, 0.6, 0, 0.5};
Line(1) = {2, 1};
Line(2) = {1, 3};
Line(3) = {3, 2};
Line(4) = {4, 2};
Line(5) = {3, 5};
Line(6) = {5, 4};
Curve Loop(1) = {1, 2, 3};
Plane Surface(1) = {1};
Curve Loop(2) = {4, -3, 5, 6};
Plane Surface(2) = {2};
