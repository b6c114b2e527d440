// Two plates side by side, not touching. The top edge of the right plate (curve 7) is
// periodic with the top edge of the left plate (curve 3), whose surface is left to gmsh (a
// Compound Surface): gmsh copies curve 3's mesh onto curve 7.
lc = 0.25;
Point(1) = {0, 0, 0, lc}; Point(2) = {2, 0, 0, lc}; Point(3) = {2, 1, 0, lc}; Point(4) = {0, 1, 0, lc};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Point(5) = {3, 0, 0, lc}; Point(6) = {5, 0, 0, lc}; Point(7) = {5, 1, 0, lc}; Point(8) = {3, 1, 0, lc};
Line(5) = {5, 6}; Line(6) = {6, 7}; Line(7) = {7, 8}; Line(8) = {8, 5};
Curve Loop(2) = {5, 6, 7, 8}; Plane Surface(2) = {2};
Compound Surface{1};
Transfinite Curve{3} = 5;
Periodic Curve{7} = {3} Translate {3, 0, 0};
