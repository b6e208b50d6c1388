julia_fractal { <0.4, 0, 0, 0> }
