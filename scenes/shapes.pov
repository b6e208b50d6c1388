// Host shapes, CSG, transforms, patterns, reflection and refraction: the constructs of
// POV-Ray's sample scenes beyond spheres and planes (scenes/README.md).
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 5 }

camera { location <0, 4, -9> look_at <0, 1, 0> angle 50 }
light_source { <-6, 10, -8> color rgb 1 }
light_source { <5, 6, -4> color rgb <0.5, 0.5, 0.6>
  spotlight point_at <1, 0, 0> radius 20 falloff 30 tightness 5 }

#declare Stone = texture {
  pigment { marble turbulence 0.8 color_map { [0 rgb <0.9, 0.85, 0.8>] [0.6 rgb <0.6, 0.5, 0.45>] [1 rgb <0.2, 0.15, 0.1>] } scale 0.7 }
  finish { phong 0.6 phong_size 60 }
}

plane { y, 0 pigment { checker color rgb 0.9 color rgb 0.2 } finish { diffuse 0.8 reflection 0.1 } }

difference {
  box { <-1, 0, -1>, <1, 2, 1> }
  sphere { <0, 2, 0>, 1.2 }
  cylinder { <-2, 0.7, 0>, <2, 0.7, 0>, 0.4 }
  texture { Stone }
  rotate 30*y translate <-2.5, 0, 1>
}

#declare I = 0;
#while (I < 5)
  cylinder { <0, 0, 0>, <0, 0.4 + 0.3*I, 0>, 0.25
    pigment { color rgb <1 - I/5, 0.3, I/5> } finish { specular 0.6 roughness 0.02 }
    translate <-2 + I, 0, -2.5> }
  #declare I = I + 1;
#end

cone { <2.5, 0, 1>, 0.9, <2.5, 2, 1>, 0.1 pigment { wood color_map { [0 rgb <0.8, 0.5, 0.2>] [1 rgb <0.4, 0.2, 0.05>] } scale 0.2 } }
torus { 0.8, 0.25 rotate 60*x translate <0.5, 1.1, 2.5> pigment { color rgb <0.2, 0.7, 0.3> } finish { phong 1 } }
sphere { <1, 0.8, -0.5>, 0.8 pigment { color rgb <1, 1, 1> filter 0.9 } interior { ior 1.5 } finish { reflection 0.1 phong 1 } }
sphere { <-0.5, 0.5, -1.2>, 0.5 pigment { color rgb 0.9 } finish { reflection { 0.3, 0.9 fresnel on } diffuse 0.1 } interior { ior 2.0 } }
