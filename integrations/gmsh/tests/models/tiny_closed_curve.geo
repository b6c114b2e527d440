// A plate with a closed spline hole far smaller than the sampling tolerance.
Point(1) = {0, 0, 0, 0.3}; Point(2) = {2, 0, 0, 0.3}; Point(3) = {2, 1, 0, 0.3}; Point(4) = {0, 1, 0, 0.3};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Point(5) = {1, 0.5, 0, 0.3}; Point(6) = {1 + 2e-10, 0.5, 0, 0.3}; Point(7) = {1 + 1e-10, 0.5 + 2e-10, 0, 0.3};
Spline(5) = {5, 6, 7, 5};
Curve Loop(1) = {1, 2, 3, 4}; Curve Loop(2) = {5};
Plane Surface(1) = {1, 2};
Point(8) = {3, 0, 0, 0.3}; Point(9) = {4, 0, 0, 0.3}; Point(10) = {4, 1, 0, 0.3}; Point(11) = {3, 1, 0, 0.3};
Line(6) = {8, 9}; Line(7) = {9, 10}; Line(8) = {10, 11}; Line(9) = {11, 8};
Curve Loop(3) = {6, 7, 8, 9}; Plane Surface(2) = {3};
