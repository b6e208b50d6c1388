// Triangles and meshes: a mesh2 terrain (its vertices and faces written by #while loops), a
// mesh of plain triangles (an icosahedron), a mesh of smooth_triangles (a dome with its normals)
// and a lone triangle, over a plane: 239 triangles, all the accelerator's (within the seed's
// 256-slot object cache); the smooth ones' normals are interpolated in the host's shading
// (scenes/README.md).
#version 3.7;
global_settings { assumed_gamma 1.0 }

camera { location <0, 4.5, -8> look_at <0, 0.6, 0> angle 50 }
light_source { <-5, 9, -7> color rgb 1 }
light_source { <6, 4, -3> color rgb <0.35, 0.35, 0.4> }
background { color rgb <0.15, 0.2, 0.3> }

plane { y, -0.6 pigment { color rgb <0.55, 0.5, 0.45> } }

// The terrain: N x N cells, two triangles each (2 N^2 = 162 triangles).
#declare N = 9;
#macro Height(X, Z) (0.35 * sin(2.1 * X + 0.4) * cos(1.7 * Z - 0.3)) #end
mesh2 {
  vertex_vectors {
    (N + 1) * (N + 1),
    #declare J = 0;
    #while (J <= N)
      #declare I = 0;
      #while (I <= N)
        #declare X = -3 + 6 * I / N;
        #declare Z = -1 + 5 * J / N;
        <X, Height(X, Z), Z>,
        #declare I = I + 1;
      #end
      #declare J = J + 1;
    #end
  }
  face_indices {
    2 * N * N,
    #declare J = 0;
    #while (J < N)
      #declare I = 0;
      #while (I < N)
        #declare A = J * (N + 1) + I;
        <A, A + 1, A + N + 2>, <A, A + N + 2, A + N + 1>,
        #declare I = I + 1;
      #end
      #declare J = J + 1;
    #end
  }
  pigment { color rgb <0.35, 0.65, 0.3> }
  finish { diffuse 0.75 }
  translate <0, -0.2, 1>
}

// An icosahedron of plain triangles (20), standing on the terrain's left.
#declare P = (1 + sqrt(5)) / 2;
#declare V = array[12] {
  <-1, P, 0>, <1, P, 0>, <-1, -P, 0>, <1, -P, 0>,
  <0, -1, P>, <0, 1, P>, <0, -1, -P>, <0, 1, -P>,
  <P, 0, -1>, <P, 0, 1>, <-P, 0, -1>, <-P, 0, 1>
}
#declare F = array[20] {
  <0, 11, 5>, <0, 5, 1>, <0, 1, 7>, <0, 7, 10>, <0, 10, 11>,
  <1, 5, 9>, <5, 11, 4>, <11, 10, 2>, <10, 7, 6>, <7, 1, 8>,
  <3, 9, 4>, <3, 4, 2>, <3, 2, 6>, <3, 6, 8>, <3, 8, 9>,
  <4, 9, 5>, <2, 4, 11>, <6, 2, 10>, <8, 6, 7>, <9, 8, 1>
}
mesh {
  #declare K = 0;
  #while (K < 20)
    triangle { V[F[K].x], V[F[K].y], V[F[K].z] }
    #declare K = K + 1;
  #end
  pigment { color rgb <0.85, 0.35, 0.25> }
  finish { phong 0.6 phong_size 40 }
  scale 0.55 rotate <20, 30, 0> translate <-1.8, 0.9, -0.6>
}

// A dome of smooth triangles: M rings of M * 2 quads on the unit half sphere, each vertex's
// normal its direction (one triangle per quad at the top: 8 + 3 * 16 = 56 triangles).
#declare M = 4;
#macro DomePoint(R, C) <sin(R * pi / (2 * M)) * cos(C * pi / M), cos(R * pi / (2 * M)), sin(R * pi / (2 * M)) * sin(C * pi / M)> #end
mesh {
  #declare R = 0;
  #while (R < M)
    #declare C = 0;
    #while (C < 2 * M)
      #declare A = DomePoint(R, C);
      #declare B = DomePoint(R, C + 1);
      #declare D = DomePoint(R + 1, C);
      #declare E = DomePoint(R + 1, C + 1);
      #if (R > 0)
        smooth_triangle { A, A, B, B, E, E }
      #end
      smooth_triangle { A, A, E, E, D, D }
      #declare C = C + 1;
    #end
    #declare R = R + 1;
  #end
  pigment { color rgb <0.3, 0.45, 0.9> }
  finish { phong 0.8 phong_size 60 }
  scale 0.8 translate <1.7, 0.1, -0.4>
}

// A lone triangle, leaning over the front.
triangle { <-0.8, -0.6, -2.2>, <0.6, -0.6, -2.6>, <0.1, 0.9, -1.9>
  pigment { color rgb <0.95, 0.85, 0.3> } finish { specular 0.4 roughness 0.05 } }
