//! POV-Ray 3.7's `TRANSFORM`: a 4x4 affine matrix and its inverse, in POV-Ray's convention
//! (row vectors: a point `p` maps to `[p 1] * M`, the translation is the last row), with
//! POV-Ray's constructors (matrices.cpp) and the parser's adjustments (express.cpp,
//! parse.cpp).

use glam::{DMat4, DVec3, DVec4};

/// POV-Ray's `M_PI_180` (POV-Ray 3.7, configbase.h).
pub const M_PI_180: f64 = 0.017_453_292_519_943_295;

/// The warnings POV-Ray 3.7's parser gives for a zero scale component (express.cpp
/// `Parse_Scale_Vector`), indexed by axis.
pub const SCALE_ZERO_WARNINGS: [&str; 3] = [
    "Illegal Value: Scale X by 0.0. Changed to 1.0.",
    "Illegal Value: Scale Y by 0.0. Changed to 1.0.",
    "Illegal Value: Scale Z by 0.0. Changed to 1.0.",
];

/// The warning POV-Ray 3.7's parser gives for an all-zero column of a `matrix` (parse.cpp
/// `Parse_Matrix`).
pub const MATRIX_ZERO_COLUMN_WARNING: &str = "Illegal matrix column: Scale by 0.0. Changed to 1.0.";

type M4 = [[f64; 4]; 4];

const IDENTITY: M4 = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

/// An affine transform and its inverse, as POV-Ray keeps them (`matrix[row][column]`, points
/// are row vectors).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    matrix: M4,
    inverse: M4,
}

impl Default for Transform {
    fn default() -> Self {
        Self::identity()
    }
}

/// `a * b` for row-vector matrices.
fn mul(a: &M4, b: &M4) -> M4 {
    let mut r = [[0.0; 4]; 4];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, cell) in row.iter_mut().enumerate() {
            *cell = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j] + a[i][3] * b[3][j];
        }
    }
    r
}

fn transpose(a: &M4) -> M4 {
    let mut r = [[0.0; 4]; 4];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, cell) in row.iter_mut().enumerate() {
            *cell = a[j][i];
        }
    }
    r
}

/// The inverse of a 4x4 matrix by cofactors, `None` when singular (POV-Ray 3.7, matrices.cpp
/// `MInvers` raises "Singular matrix in MInvers." there).
fn invert(m: &M4) -> Option<M4> {
    let minor = |r: usize, c: usize| -> f64 {
        let rows: Vec<usize> = (0..4).filter(|&i| i != r).collect();
        let cols: Vec<usize> = (0..4).filter(|&j| j != c).collect();
        let e = |i: usize, j: usize| m[rows[i]][cols[j]];
        e(0, 0) * (e(1, 1) * e(2, 2) - e(1, 2) * e(2, 1))
            - e(0, 1) * (e(1, 0) * e(2, 2) - e(1, 2) * e(2, 0))
            + e(0, 2) * (e(1, 0) * e(2, 1) - e(1, 1) * e(2, 0))
    };
    let mut cof = [[0.0; 4]; 4];
    for (r, row) in cof.iter_mut().enumerate() {
        for (c, cell) in row.iter_mut().enumerate() {
            let sign = if (r + c) % 2 == 0 { 1.0 } else { -1.0 };
            *cell = sign * minor(r, c);
        }
    }
    let det = m[0][0] * cof[0][0] + m[0][1] * cof[0][1] + m[0][2] * cof[0][2] + m[0][3] * cof[0][3];
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let mut inv = [[0.0; 4]; 4];
    for (i, row) in inv.iter_mut().enumerate() {
        for (j, cell) in row.iter_mut().enumerate() {
            // The inverse is the adjugate (transposed cofactors) over the determinant.
            *cell = cof[j][i] / det;
        }
    }
    Some(inv)
}

impl Transform {
    /// The identity.
    pub fn identity() -> Self {
        Self {
            matrix: IDENTITY,
            inverse: IDENTITY,
        }
    }

    /// `translate v` (POV-Ray 3.7, matrices.cpp `Compute_Translation_Transform`).
    pub fn translate(v: DVec3) -> Self {
        let mut t = Self::identity();
        t.matrix[3][0] = v.x;
        t.matrix[3][1] = v.y;
        t.matrix[3][2] = v.z;
        t.inverse[3][0] = -v.x;
        t.inverse[3][1] = -v.y;
        t.inverse[3][2] = -v.z;
        t
    }

    /// `scale v`, with POV-Ray's parser replacing a zero component by 1.0 (the warnings it
    /// gives are [`Transform::scale_warnings`]).
    pub fn scale(v: DVec3) -> Self {
        let fix = |c: f64| if c == 0.0 { 1.0 } else { c };
        Self::scale_raw(DVec3::new(fix(v.x), fix(v.y), fix(v.z)))
    }

    /// The warnings POV-Ray 3.7 gives for `scale v` (one per zero component, in axis order).
    pub fn scale_warnings(v: DVec3) -> Vec<&'static str> {
        (0..3)
            .filter(|&i| v[i] == 0.0)
            .map(|i| SCALE_ZERO_WARNINGS[i])
            .collect()
    }

    /// A scaling transform without the parser's zero check (POV-Ray 3.7, matrices.cpp
    /// `Compute_Scaling_Transform`).
    fn scale_raw(v: DVec3) -> Self {
        let mut t = Self::identity();
        t.matrix[0][0] = v.x;
        t.matrix[1][1] = v.y;
        t.matrix[2][2] = v.z;
        t.inverse[0][0] = 1.0 / v.x;
        t.inverse[1][1] = 1.0 / v.y;
        t.inverse[2][2] = 1.0 / v.z;
        t
    }

    /// `rotate degrees`: about x, then y, then z, each by POV-Ray's left-handed rule (POV-Ray
    /// 3.7, matrices.cpp `Compute_Rotation_Transform`): `rotate <0,90,0>` takes +x to -z,
    /// +z to +x; `rotate <0,0,90>` takes +x to +y.
    pub fn rotate(degrees: DVec3) -> Self {
        let r = degrees * M_PI_180;
        let (sx, cx) = r.x.sin_cos();
        let (sy, cy) = r.y.sin_cos();
        let (sz, cz) = r.z.sin_cos();
        let mut mx = IDENTITY;
        mx[1][1] = cx;
        mx[2][2] = cx;
        mx[1][2] = sx;
        mx[2][1] = -sx;
        let mut my = IDENTITY;
        my[0][0] = cy;
        my[2][2] = cy;
        my[0][2] = -sy;
        my[2][0] = sy;
        let mut mz = IDENTITY;
        mz[0][0] = cz;
        mz[1][1] = cz;
        mz[0][1] = sz;
        mz[1][0] = -sz;
        let matrix = mul(&mul(&mx, &my), &mz);
        // Each factor is a rotation: its inverse is its transpose.
        let inverse = mul(&mul(&transpose(&mz), &transpose(&my)), &transpose(&mx));
        Self { matrix, inverse }
    }

    /// `matrix <m00, m01, m02, m10, ..., m32>`: the 12 values row by row (the last row is the
    /// translation), with POV-Ray's parser replacing an all-zero column of the 3x3 part by a
    /// 1.0 on the diagonal (the warnings are [`Transform::matrix_warnings`]). `None` when the
    /// matrix is singular (POV-Ray stops with "Singular matrix in MInvers.").
    pub fn matrix(values: [f64; 12]) -> Option<Self> {
        let mut m = IDENTITY;
        for i in 0..4 {
            for j in 0..3 {
                m[i][j] = values[i * 3 + j];
            }
            m[i][3] = if i == 3 { 1.0 } else { 0.0 };
        }
        for i in 0..3 {
            if zero_column(&m, i) {
                m[i][i] = 1.0;
            }
        }
        Self::from_rows(m)
    }

    /// The warnings POV-Ray 3.7 gives for `matrix values` (one per all-zero column).
    pub fn matrix_warnings(values: [f64; 12]) -> Vec<&'static str> {
        let mut m = IDENTITY;
        for i in 0..4 {
            for j in 0..3 {
                m[i][j] = values[i * 3 + j];
            }
        }
        (0..3)
            .filter(|&i| zero_column(&m, i))
            .map(|_| MATRIX_ZERO_COLUMN_WARNING)
            .collect()
    }

    /// A transform from its 4x4 matrix in POV-Ray's row-vector layout; `None` if singular.
    pub fn from_rows(rows: [[f64; 4]; 4]) -> Option<Self> {
        invert(&rows).map(|inverse| Self {
            matrix: rows,
            inverse,
        })
    }

    /// The rotation `vaxis_rotate` uses: `degrees` about `axis` (normalized here), by
    /// POV-Ray's left-handed rule (POV-Ray 3.7, matrices.cpp
    /// `Compute_Axis_Rotation_Transform`).
    pub fn axis_rotate(axis: DVec3, degrees: f64) -> Self {
        Self::axis_rotate_radians(axis, degrees * M_PI_180)
    }

    fn axis_rotate_radians(axis: DVec3, angle: f64) -> Self {
        let v = axis / axis.length();
        let (s, c) = angle.sin_cos();
        let mut m = IDENTITY;
        m[0][0] = v.x * v.x + c * (1.0 - v.x * v.x);
        m[0][1] = v.x * v.y * (1.0 - c) + v.z * s;
        m[0][2] = v.x * v.z * (1.0 - c) - v.y * s;
        m[1][0] = v.x * v.y * (1.0 - c) - v.z * s;
        m[1][1] = v.y * v.y + c * (1.0 - v.y * v.y);
        m[1][2] = v.y * v.z * (1.0 - c) + v.x * s;
        m[2][0] = v.x * v.z * (1.0 - c) + v.y * s;
        m[2][1] = v.y * v.z * (1.0 - c) - v.x * s;
        m[2][2] = v.z * v.z + c * (1.0 - v.z * v.z);
        Self {
            matrix: m,
            inverse: transpose(&m),
        }
    }

    /// The frame POV-Ray puts a cone, cylinder or disc in: scale `<radius, radius, length>`,
    /// turn +z onto `up` (unit), move to `origin` (POV-Ray 3.7, matrices.cpp
    /// `Compute_Coordinate_Transform`).
    pub fn coordinate(origin: DVec3, up: DVec3, radius: f64, length: f64) -> Self {
        let mut up = up;
        let scale = Self::scale_raw(DVec3::new(radius, radius, length));
        let axis = if up.z.abs() > 1.0 - super::EPSILON {
            up.z = if up.z < 0.0 { -1.0 } else { 1.0 };
            DVec3::X
        } else {
            DVec3::new(-up.y, up.x, 0.0)
        };
        scale
            .then(&Self::axis_rotate_radians(axis, up.z.acos()))
            .then(&Self::translate(origin))
    }

    /// `self` then `other` (POV-Ray 3.7, matrices.cpp `Compose_Transforms`: an object
    /// transformed by `self` and afterwards by `other`).
    pub fn then(&self, other: &Transform) -> Transform {
        Transform {
            matrix: mul(&self.matrix, &other.matrix),
            inverse: mul(&other.inverse, &self.inverse),
        }
    }

    /// The inverse transform (POV-Ray's `inverse` in a `transform { }` block).
    pub fn inverse(&self) -> Transform {
        Transform {
            matrix: self.inverse,
            inverse: self.matrix,
        }
    }

    /// The matrix, POV-Ray's layout (`[row][column]`, translation in row 3).
    pub fn rows(&self) -> &[[f64; 4]; 4] {
        &self.matrix
    }

    /// The inverse matrix, same layout.
    pub fn inverse_rows(&self) -> &[[f64; 4]; 4] {
        &self.inverse
    }

    /// The matrix as a glam (column-vector) matrix: `to_dmat4() * p.extend(1.0)`.
    pub fn to_dmat4(&self) -> DMat4 {
        let m = &self.matrix;
        DMat4::from_cols(
            DVec4::new(m[0][0], m[0][1], m[0][2], m[0][3]),
            DVec4::new(m[1][0], m[1][1], m[1][2], m[1][3]),
            DVec4::new(m[2][0], m[2][1], m[2][2], m[2][3]),
            DVec4::new(m[3][0], m[3][1], m[3][2], m[3][3]),
        )
    }

    /// Whether this is exactly the identity.
    pub fn is_identity(&self) -> bool {
        self.matrix == IDENTITY
    }

    /// A point through the transform (POV-Ray 3.7, matrices.cpp `MTransPoint`).
    #[inline]
    pub fn transform_point(&self, p: DVec3) -> DVec3 {
        point(&self.matrix, p)
    }

    /// A point through the inverse (`MInvTransPoint`).
    #[inline]
    pub fn inverse_transform_point(&self, p: DVec3) -> DVec3 {
        point(&self.inverse, p)
    }

    /// A direction through the transform (`MTransDirection`: no translation).
    #[inline]
    pub fn transform_direction(&self, d: DVec3) -> DVec3 {
        direction(&self.matrix, d)
    }

    /// A direction through the inverse (`MInvTransDirection`).
    #[inline]
    pub fn inverse_transform_direction(&self, d: DVec3) -> DVec3 {
        direction(&self.inverse, d)
    }

    /// A normal through the transform: by the inverse transpose, not normalized
    /// (`MTransNormal`).
    #[inline]
    pub fn transform_normal(&self, n: DVec3) -> DVec3 {
        normal(&self.inverse, n)
    }

    /// A normal through the inverse transform (`MInvTransNormal`).
    #[inline]
    pub fn inverse_transform_normal(&self, n: DVec3) -> DVec3 {
        normal(&self.matrix, n)
    }
}

fn zero_column(m: &M4, i: usize) -> bool {
    m[0][i].abs() < super::EPSILON
        && m[1][i].abs() < super::EPSILON
        && m[2][i].abs() < super::EPSILON
}

#[inline]
fn point(m: &M4, v: DVec3) -> DVec3 {
    DVec3::new(
        v.x * m[0][0] + v.y * m[1][0] + v.z * m[2][0] + m[3][0],
        v.x * m[0][1] + v.y * m[1][1] + v.z * m[2][1] + m[3][1],
        v.x * m[0][2] + v.y * m[1][2] + v.z * m[2][2] + m[3][2],
    )
}

#[inline]
fn direction(m: &M4, v: DVec3) -> DVec3 {
    DVec3::new(
        v.x * m[0][0] + v.y * m[1][0] + v.z * m[2][0],
        v.x * m[0][1] + v.y * m[1][1] + v.z * m[2][1],
        v.x * m[0][2] + v.y * m[1][2] + v.z * m[2][2],
    )
}

#[inline]
fn normal(m: &M4, v: DVec3) -> DVec3 {
    DVec3::new(
        v.x * m[0][0] + v.y * m[0][1] + v.z * m[0][2],
        v.x * m[1][0] + v.y * m[1][1] + v.z * m[1][2],
        v.x * m[2][0] + v.y * m[2][1] + v.z * m[2][2],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DVec3, b: DVec3) -> bool {
        (a - b).length() < 1e-12
    }

    #[test]
    fn rotate_is_left_handed_like_povray() {
        let ry = Transform::rotate(DVec3::new(0.0, 90.0, 0.0));
        assert!(
            close(ry.transform_point(DVec3::X), -DVec3::Z),
            "{:?}",
            ry.transform_point(DVec3::X)
        );
        assert!(close(ry.transform_point(DVec3::Z), DVec3::X));
        let rz = Transform::rotate(DVec3::new(0.0, 0.0, 90.0));
        assert!(close(rz.transform_point(DVec3::X), DVec3::Y));
        let rx = Transform::rotate(DVec3::new(90.0, 0.0, 0.0));
        assert!(close(rx.transform_point(DVec3::Y), DVec3::Z));
    }

    #[test]
    fn rotate_applies_x_then_y_then_z() {
        let r = Transform::rotate(DVec3::new(30.0, 40.0, 50.0));
        let seq = Transform::rotate(DVec3::new(30.0, 0.0, 0.0))
            .then(&Transform::rotate(DVec3::new(0.0, 40.0, 0.0)))
            .then(&Transform::rotate(DVec3::new(0.0, 0.0, 50.0)));
        let p = DVec3::new(0.3, -1.2, 2.5);
        assert!(close(r.transform_point(p), seq.transform_point(p)));
        assert!(close(r.inverse_transform_point(r.transform_point(p)), p));
    }

    #[test]
    fn axis_rotate_matches_rotate_about_axes() {
        let a = Transform::axis_rotate(DVec3::new(0.0, 2.0, 0.0), 90.0);
        assert!(close(a.transform_point(DVec3::X), -DVec3::Z));
        let b = Transform::axis_rotate(DVec3::new(1.0, 1.0, 1.0), 120.0);
        assert!(close(b.transform_point(DVec3::X), DVec3::Y));
    }

    #[test]
    fn then_applies_self_first() {
        let t = Transform::translate(DVec3::X).then(&Transform::scale(DVec3::splat(2.0)));
        assert!(close(
            t.transform_point(DVec3::ZERO),
            DVec3::new(2.0, 0.0, 0.0)
        ));
        let u = Transform::scale(DVec3::splat(2.0)).then(&Transform::translate(DVec3::X));
        assert!(close(u.transform_point(DVec3::ZERO), DVec3::X));
        let p = DVec3::new(1.0, 2.0, 3.0);
        assert!(close(t.inverse_transform_point(t.transform_point(p)), p));
        assert!(close(t.inverse().transform_point(t.transform_point(p)), p));
    }

    #[test]
    fn scale_replaces_zero_like_the_parser() {
        let v = DVec3::new(0.0, 2.0, 0.0);
        let s = Transform::scale(v);
        assert!(close(
            s.transform_point(DVec3::ONE),
            DVec3::new(1.0, 2.0, 1.0)
        ));
        assert_eq!(
            Transform::scale_warnings(v),
            vec![SCALE_ZERO_WARNINGS[0], SCALE_ZERO_WARNINGS[2]]
        );
    }

    #[test]
    fn matrix_keyword_rows_and_zero_column() {
        let m = Transform::matrix([1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 2.0, 3.0])
            .unwrap();
        assert!(close(
            m.transform_point(DVec3::ZERO),
            DVec3::new(1.0, 2.0, 3.0)
        ));
        let shear = Transform::matrix([1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
            .unwrap();
        assert!(close(
            shear.transform_point(DVec3::X),
            DVec3::new(1.0, 1.0, 0.0)
        ));
        let p = DVec3::new(0.5, -2.0, 7.0);
        assert!(close(
            shear.inverse_transform_point(shear.transform_point(p)),
            p
        ));
        let zero = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
        assert_eq!(
            Transform::matrix_warnings(zero),
            vec![MATRIX_ZERO_COLUMN_WARNING]
        );
        assert!(close(
            Transform::matrix(zero).unwrap().transform_point(DVec3::Y),
            DVec3::Y
        ));
    }

    #[test]
    fn normals_use_the_inverse_transpose() {
        let s = Transform::scale(DVec3::new(2.0, 1.0, 1.0));
        // The plane x + y = 0 scaled by 2 in x becomes x/2 + y = 0, normal (0.5, 1, 0).
        let n = s.transform_normal(DVec3::new(1.0, 1.0, 0.0));
        assert!(close(n, DVec3::new(0.5, 1.0, 0.0)));
        assert!(close(
            s.inverse_transform_normal(n),
            DVec3::new(1.0, 1.0, 0.0)
        ));
        let m = s.to_dmat4();
        assert!(close(
            m.transform_point3(DVec3::ONE),
            s.transform_point(DVec3::ONE)
        ));
    }

    #[test]
    fn coordinate_frame_maps_z_onto_the_axis() {
        let up = DVec3::new(1.0, 2.0, 2.0) / 3.0;
        let c = Transform::coordinate(DVec3::new(1.0, 1.0, 1.0), up, 0.5, 3.0);
        assert!(close(c.transform_point(DVec3::ZERO), DVec3::ONE));
        assert!(close(c.transform_point(DVec3::Z), DVec3::ONE + up * 3.0));
        let down = Transform::coordinate(DVec3::ZERO, -DVec3::Z, 1.0, 1.0);
        assert!(close(down.transform_point(DVec3::Z), -DVec3::Z));
    }
}
