//! The solids robots and people are made of, with closed-form ray tests: vertical prisms over
//! convex polygons (boxes among them) and vertical cylinders. parry's general convex ray test
//! (GJK) is about ten times slower for these; the tests check both agree.

use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::Ray;

/// A solid in its own frame, standing along z between `bottom` and `top`.
#[derive(Clone, Debug, PartialEq)]
pub enum Solid {
    /// A prism over a convex polygon: each side as an outward normal and offset in the plane
    /// (`n . p <= offset` inside).
    Prism {
        sides: Vec<([f64; 2], f64)>,
        bottom: f64,
        top: f64,
    },
    /// A cylinder around the z axis.
    Cylinder { radius: f64, bottom: f64, top: f64 },
}

impl Solid {
    /// The prism over the convex polygon `points` (either winding).
    pub fn prism(points: &[[f64; 2]], bottom: f64, top: f64) -> Self {
        let n = points.len();
        let area2: f64 = (0..n)
            .map(|i| {
                let (a, b) = (points[i], points[(i + 1) % n]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum();
        let sign = area2.signum();
        let sides = (0..n)
            .filter_map(|i| {
                let (a, b) = (points[i], points[(i + 1) % n]);
                let edge = [b[0] - a[0], b[1] - a[1]];
                let length = edge[0].hypot(edge[1]);
                (length > 1e-12).then(|| {
                    // A counter-clockwise polygon has its outside to the right of each edge.
                    let normal = [sign * edge[1] / length, -sign * edge[0] / length];
                    (normal, normal[0] * a[0] + normal[1] * a[1])
                })
            })
            .collect();
        Solid::Prism { sides, bottom, top }
    }

    /// The box of half-extents `half` centred on the origin.
    pub fn cuboid(half: Vector) -> Self {
        let (x, y) = (half.x, half.y);
        Self::prism(&[[-x, -y], [x, -y], [x, y], [-x, y]], -half.z, half.z)
    }

    /// The cylinder of `radius` around the z axis, `half_height` above and below the origin.
    pub fn cylinder(radius: f64, half_height: f64) -> Self {
        Solid::Cylinder {
            radius,
            bottom: -half_height,
            top: half_height,
        }
    }

    /// The vertical cylinder holding the solid, in its own frame.
    pub fn column(&self) -> Column {
        match self {
            Solid::Prism { sides, bottom, top } => {
                let corners = prism_corners(sides);
                let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
                for c in &corners {
                    for k in 0..2 {
                        lo[k] = lo[k].min(c[k]);
                        hi[k] = hi[k].max(c[k]);
                    }
                }
                let centre = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
                let radius = corners
                    .iter()
                    .map(|c| (c[0] - centre[0]).hypot(c[1] - centre[1]))
                    .fold(0.0, f64::max);
                Column {
                    centre,
                    // A hair wider than the corners, for rounding.
                    radius: radius * (1.0 + 1e-9) + 1e-12,
                    bottom: *bottom,
                    top: *top,
                }
            }
            Solid::Cylinder {
                radius,
                bottom,
                top,
            } => Column {
                centre: [0.0, 0.0],
                radius: *radius,
                bottom: *bottom,
                top: *top,
            },
        }
    }

    /// Centre and radius of a sphere holding the solid placed at `pose`.
    pub fn bounding_sphere(&self, pose: &Pose) -> (Vector, f64) {
        let (planar, bottom, top) = self.upright_extent();
        let centre = pose * Vector::new(0.0, 0.0, 0.5 * (bottom + top));
        (centre, planar.hypot(0.5 * (top - bottom)))
    }

    /// Radius around its own z axis and height range of the solid, in its own frame.
    pub fn upright_extent(&self) -> (f64, f64, f64) {
        match self {
            Solid::Prism { sides, bottom, top } => {
                // The polygon lies within the largest side offset of its centroid-free origin
                // only approximately; bound by the corners instead.
                let corners = prism_corners(sides);
                let r = corners.iter().map(|c| c[0].hypot(c[1])).fold(0.0, f64::max);
                (r, *bottom, *top)
            }
            Solid::Cylinder {
                radius,
                bottom,
                top,
            } => (*radius, *bottom, *top),
        }
    }

    /// Distance and outward normal (world frame) of the first hit along `ray` (unit direction),
    /// with the solid at `pose`, if nearer than `limit`. A ray starting inside hits nothing.
    pub fn cast(&self, pose: &Pose, ray: &Ray, limit: f64) -> Option<(f64, Vector)> {
        let local = ray.inverse_transform_by(pose);
        self.cast_local(local.origin, local.dir, limit)
            .map(|(t, n)| (t, pose.rotation * n))
    }

    /// [`cast`](Self::cast) for a ray already in the solid's own frame; the normal is in that
    /// frame too.
    pub fn cast_local(&self, o: Vector, d: Vector, limit: f64) -> Option<(f64, Vector)> {
        let (bottom, top) = match self {
            Solid::Prism { bottom, top, .. } | Solid::Cylinder { bottom, top, .. } => {
                (*bottom, *top)
            }
        };
        let (mut near, mut far) = (0.0f64, limit);
        let mut normal = None;
        if d.z != 0.0 {
            let inverse = 1.0 / d.z;
            let (a, b) = ((bottom - o.z) * inverse, (top - o.z) * inverse);
            let (entry, exit, n) = if a <= b {
                (a, b, Vector::new(0.0, 0.0, -1.0))
            } else {
                (b, a, Vector::new(0.0, 0.0, 1.0))
            };
            if entry > near {
                near = entry;
                normal = Some(n);
            }
            far = far.min(exit);
            if near > far {
                return None;
            }
        } else if o.z < bottom || o.z > top {
            return None;
        }
        match self {
            Solid::Prism { sides, .. } => {
                for &(n, offset) in sides {
                    let towards = n[0] * d.x + n[1] * d.y;
                    let room = offset - (n[0] * o.x + n[1] * o.y);
                    // The side's crossing t = room / towards, divided out only where it moves
                    // the entry or exit.
                    if towards < 0.0 {
                        if room < near * towards {
                            near = room / towards;
                            normal = Some(Vector::new(n[0], n[1], 0.0));
                        }
                    } else if towards > 0.0 {
                        if room < far * towards {
                            far = room / towards;
                        }
                    } else if room < 0.0 {
                        return None;
                    }
                    if near > far {
                        return None;
                    }
                }
            }
            Solid::Cylinder { radius, .. } => {
                let a = d.x * d.x + d.y * d.y;
                let b = o.x * d.x + o.y * d.y;
                let c = o.x * o.x + o.y * o.y - radius * radius;
                if a == 0.0 {
                    if c > 0.0 {
                        return None;
                    }
                } else {
                    let disc = b * b - a * c;
                    if disc < 0.0 {
                        return None;
                    }
                    let root = disc.sqrt();
                    let (entry, exit) = ((-b - root) / a, (-b + root) / a);
                    if entry > near {
                        near = entry;
                        let p = o + d * entry;
                        normal = Some(Vector::new(p.x / radius, p.y / radius, 0.0));
                    }
                    far = far.min(exit);
                }
                if near > far {
                    return None;
                }
            }
        }
        normal.map(|n| (near, n))
    }
}

/// A vertical cylinder holding a solid, for rejecting rays before the exact test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Column {
    pub centre: [f64; 2],
    pub radius: f64,
    pub bottom: f64,
    pub top: f64,
}

impl Column {
    /// The column moved by `by`.
    pub fn shifted(self, by: Vector) -> Self {
        Self {
            centre: [self.centre[0] + by.x, self.centre[1] + by.y],
            bottom: self.bottom + by.z,
            top: self.top + by.z,
            ..self
        }
    }

    /// The smallest column around the origin's axis that holds `self`.
    pub fn around_axis(self) -> Self {
        Self {
            centre: [0.0, 0.0],
            radius: self.radius + self.centre[0].hypot(self.centre[1]),
            ..self
        }
    }

    /// The smallest column of this kind holding both.
    pub fn union_on_axis(self, other: Self) -> Self {
        let (a, b) = (self.around_axis(), other.around_axis());
        Self {
            centre: [0.0, 0.0],
            radius: a.radius.max(b.radius),
            bottom: a.bottom.min(b.bottom),
            top: a.top.max(b.top),
        }
    }

    /// Whether the ray from `o` along unit `d` may enter the column before `limit` (may: the
    /// test is conservative). `planar_inverse` is 1 / |(d.x, d.y)|, worked out once per ray.
    pub fn admits(&self, o: Vector, d: Vector, planar_inverse: f64, limit: f64) -> bool {
        let (dx, dy) = (self.centre[0] - o.x, self.centre[1] - o.y);
        let planar = d.x * d.x + d.y * d.y;
        let squared = dx * dx + dy * dy;
        let radius2 = self.radius * self.radius;
        let (t_in, t_out) = if planar < 1e-12 {
            if squared > radius2 {
                return false;
            }
            (0.0, limit)
        } else {
            let along = (dx * d.x + dy * d.y) * planar_inverse * planar_inverse;
            if radius2 < squared - along * along * planar {
                return false;
            }
            // The chord's half-length bounded by the radius, so no square root per column.
            let half = self.radius * planar_inverse;
            (along - half, along + half)
        };
        let (t0, t1) = (t_in.max(0.0), t_out.min(limit));
        if t0 > t1 {
            return false;
        }
        let (z0, z1) = (o.z + t0 * d.z, o.z + t1 * d.z);
        z0.min(z1) <= self.top && z0.max(z1) >= self.bottom
    }
}

/// The corners of a prism's polygon, from consecutive sides' intersections.
fn prism_corners(sides: &[([f64; 2], f64)]) -> Vec<[f64; 2]> {
    (0..sides.len())
        .filter_map(|i| {
            let ((n1, c1), (n2, c2)) = (sides[i], sides[(i + 1) % sides.len()]);
            let det = n1[0] * n2[1] - n1[1] * n2[0];
            (det.abs() > 1e-12).then(|| {
                [
                    (c1 * n2[1] - c2 * n1[1]) / det,
                    (n1[0] * c2 - n2[0] * c1) / det,
                ]
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::query::RayCast;
    use parry3d_f64::shape::{ConvexPolyhedron, Cylinder};

    /// Rays from around a solid at `pose` towards points near it, as a little LCG draws them.
    fn rays_around(centre: Vector, spread: f64, count: usize) -> Vec<Ray> {
        let mut k = 1u64;
        let mut draw = || {
            k = k
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (k >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..count)
            .map(|i| {
                let angle = i as f64 * 0.0211;
                let origin = centre
                    + Vector::new(0.6 * angle.cos(), 0.6 * angle.sin(), 0.3 * (draw() - 0.5));
                let target = centre
                    + Vector::new(
                        spread * (draw() - 0.5),
                        spread * (draw() - 0.5),
                        spread * (draw() - 0.5),
                    );
                Ray::new(origin, (target - origin).normalize())
            })
            .collect()
    }

    /// Whether both hit (and then where alike, the normals within `normal_tolerance`: parry's
    /// GJK-based normals of curved solids are approximate), or both miss.
    fn agree(
        ours: Option<(f64, Vector)>,
        theirs: Option<(f64, Vector)>,
        normal_tolerance: f64,
        what: &str,
    ) -> bool {
        assert_eq!(
            ours.is_some(),
            theirs.is_some(),
            "{what}: {ours:?} vs {theirs:?}"
        );
        if let (Some((t, n)), Some((u, m))) = (ours, theirs) {
            assert!((t - u).abs() < 1e-7, "{what}: {t} vs {u}");
            assert!(
                (n - m).length() < normal_tolerance,
                "{what}: {n:?} vs {m:?}"
            );
            return true;
        }
        false
    }

    #[test]
    fn prisms_agree_with_parrys_convex_hull() {
        let footprint = [
            [-0.03, -0.055],
            [0.058, -0.055],
            [0.074, -0.03],
            [0.08, 0.0],
            [0.074, 0.03],
            [0.058, 0.055],
            [-0.03, 0.055],
        ];
        let prism = Solid::prism(&footprint, 0.0, 0.053);
        let points: Vec<Vector> = footprint
            .iter()
            .flat_map(|p| [Vector::new(p[0], p[1], 0.0), Vector::new(p[0], p[1], 0.053)])
            .collect();
        let hull = ConvexPolyhedron::from_convex_hull(&points).unwrap();
        let pose = Pose::new(Vector::new(1.0, 2.0, 0.0), Vector::new(0.0, 0.0, 0.7));
        let hits = rays_around(Vector::new(1.0, 2.0, 0.03), 0.15, 3000)
            .iter()
            .enumerate()
            .filter(|(i, ray)| {
                let theirs = hull
                    .cast_ray_and_get_normal(&pose, ray, f64::MAX, true)
                    .map(|h| (h.time_of_impact, h.normal));
                agree(
                    prism.cast(&pose, ray, f64::MAX),
                    theirs,
                    1e-6,
                    &format!("ray {i}"),
                )
            })
            .count();
        assert!(hits > 1000, "{hits} hits");
        let (centre, radius) = prism.bounding_sphere(&pose);
        assert!((centre - Vector::new(1.0, 2.0, 0.0265)).length() < 1e-12);
        assert!((radius - 0.08f64.hypot(0.0265)).abs() < 1e-9, "{radius}");
    }

    #[test]
    fn columns_admit_every_ray_that_hits() {
        let footprint = [[-0.03, -0.055], [0.08, -0.04], [0.08, 0.04], [-0.03, 0.055]];
        let solids = [
            Solid::prism(&footprint, 0.0, 0.053),
            Solid::cuboid(Vector::new(0.04, 0.035, 0.06)),
            Solid::cylinder(0.065, 0.45),
        ];
        for solid in &solids {
            let column = solid.column();
            let (mut hits, mut turned_away) = (0, 0);
            for ray in rays_around(Vector::new(0.02, 0.0, 0.03), 0.4, 4000) {
                let (o, d) = (ray.origin, ray.dir);
                let planar_inverse = 1.0 / d.x.hypot(d.y);
                for limit in [f64::MAX, 0.5] {
                    let admitted = column.admits(o, d, planar_inverse, limit);
                    if solid.cast_local(o, d, limit).is_some() {
                        hits += 1;
                        assert!(admitted, "{solid:?}: {ray:?} up to {limit}");
                    } else if !admitted {
                        turned_away += 1;
                    }
                }
            }
            assert!(
                hits > 100 && turned_away > 1000,
                "{hits} hits, {turned_away} rejected"
            );
        }
    }

    #[test]
    fn cylinders_agree_with_parrys() {
        let ours = Solid::cylinder(0.065, 0.45);
        // parry's cylinder stands along y: turn it upright.
        let theirs = Cylinder::new(0.45, 0.065);
        let at = Vector::new(3.0, -1.0, 0.53);
        let upright = Pose::new(at, Vector::new(std::f64::consts::FRAC_PI_2, 0.0, 0.0));
        let plain = Pose::from_translation(at);
        let hits = rays_around(at, 1.2, 3000)
            .iter()
            .enumerate()
            .filter(|(i, ray)| {
                let reference = theirs
                    .cast_ray_and_get_normal(&upright, ray, f64::MAX, true)
                    .map(|h| (h.time_of_impact, h.normal));
                agree(
                    ours.cast(&plain, ray, f64::MAX),
                    reference,
                    1e-3,
                    &format!("ray {i}"),
                )
            })
            .count();
        assert!(hits > 250, "{hits} hits");
    }
}
