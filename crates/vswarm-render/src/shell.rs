//! The arena's fixed shell in closed form: the floor, the walls as rectangular rings around it, the
//! room's curtains and ceiling. Every wall, the curtains and the floor are axis-aligned, so a ray's
//! first hit is a handful of divisions instead of a search over boxes.

use parry3d_f64::math::Vector;
use parry3d_f64::query::Ray;
use vswarm_spec::Arena;

/// Which surface of the shell a ray hit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShellSurface {
    Floor,
    Ceiling,
    /// A wall (index, innermost first): its inner face or its top.
    Wall(usize),
    Curtain,
}

/// A ray's first hit on the shell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShellHit {
    pub distance: f64,
    pub normal: Vector,
    pub surface: ShellSurface,
}

/// An axis-aligned rectangle of the floor plane.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Rect {
    min: [f64; 2],
    max: [f64; 2],
}

impl Rect {
    fn grown(&self, by: f64) -> Self {
        Self {
            min: [self.min[0] - by, self.min[1] - by],
            max: [self.max[0] + by, self.max[1] + by],
        }
    }

    fn contains(&self, p: Vector) -> bool {
        (self.min[0]..=self.max[0]).contains(&p.x) && (self.min[1]..=self.max[1]).contains(&p.y)
    }

    /// Where a ray from inside leaves the rectangle: distance and the inward normal of that side.
    fn exit(&self, ray: &Probe) -> (f64, Vector) {
        let along = |o: f64, d: f64, inverse: f64, lo: f64, hi: f64| {
            if d > 0.0 {
                ((hi - o) * inverse, -1.0)
            } else if d < 0.0 {
                ((lo - o) * inverse, 1.0)
            } else {
                (f64::INFINITY, 0.0)
            }
        };
        let (o, d) = (ray.origin, ray.dir);
        let (tx, nx) = along(o.x, d.x, ray.inverse[0], self.min[0], self.max[0]);
        let (ty, ny) = along(o.y, d.y, ray.inverse[1], self.min[1], self.max[1]);
        if tx <= ty {
            (tx, Vector::new(nx, 0.0, 0.0))
        } else {
            (ty, Vector::new(0.0, ny, 0.0))
        }
    }
}

/// A ray with its direction's reciprocals, worked out once for all the shell's planes.
struct Probe {
    origin: Vector,
    dir: Vector,
    inverse: [f64; 3],
}

impl Probe {
    fn new(ray: &Ray) -> Self {
        let d = ray.dir;
        Self {
            origin: ray.origin,
            dir: d,
            inverse: [1.0 / d.x, 1.0 / d.y, 1.0 / d.z],
        }
    }
}

/// A ray from inside leaving nested rectangles: the side it leaves each by along x and along y
/// is fixed by its direction, so each exit is two products and a comparison.
struct Outward {
    origin: [f64; 2],
    inverse: [f64; 2],
    /// Leaves by the high side along the axis (the reciprocal's sign, so that a direction of
    /// -0 gives an exit at infinity too).
    towards_max: [bool; 2],
}

impl Outward {
    fn new(ray: &Ray) -> Self {
        let inverse = [1.0 / ray.dir.x, 1.0 / ray.dir.y];
        Self {
            origin: [ray.origin.x, ray.origin.y],
            inverse,
            towards_max: inverse.map(|i| i > 0.0),
        }
    }

    /// Distance to the side of `rect` the ray leaves by, and that side's axis.
    #[inline]
    fn exit(&self, rect: &Rect) -> (f64, usize) {
        let along = |k: usize| {
            let bound = if self.towards_max[k] {
                rect.max[k]
            } else {
                rect.min[k]
            };
            (bound - self.origin[k]) * self.inverse[k]
        };
        let (tx, ty) = (along(0), along(1));
        if tx <= ty { (tx, 0) } else { (ty, 1) }
    }

    /// The inward normal of the side left along `axis`.
    fn inward_normal(&self, axis: usize) -> Vector {
        let n = if self.towards_max[axis] { -1.0 } else { 1.0 };
        if axis == 0 {
            Vector::new(n, 0.0, 0.0)
        } else {
            Vector::new(0.0, n, 0.0)
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Ring {
    inner: Rect,
    outer: Rect,
    height: f64,
}

impl Ring {
    /// The ring's inner face or top along a ray starting inside its inner rectangle.
    fn hit(&self, ray: &Probe) -> Option<(f64, Vector)> {
        let (t_in, normal) = self.inner.exit(ray);
        let z_in = ray.origin.z + t_in * ray.dir.z;
        if (0.0..=self.height).contains(&z_in) {
            return Some((t_in, normal));
        }
        if z_in > self.height && ray.dir.z < 0.0 {
            let t_top = (self.height - ray.origin.z) * ray.inverse[2];
            let (t_out, _) = self.outer.exit(ray);
            if t_top <= t_out {
                return Some((t_top, Vector::new(0.0, 0.0, 1.0)));
            }
        }
        None
    }

    /// The same for a ray from anywhere: the ring as four boxes.
    fn hit_from_anywhere(&self, ray: &Ray) -> Option<(f64, Vector)> {
        let (i, o) = (self.inner, self.outer);
        let boxes = [
            ([o.min[0], o.min[1]], [o.max[0], i.min[1]]),
            ([o.min[0], i.max[1]], [o.max[0], o.max[1]]),
            ([o.min[0], i.min[1]], [i.min[0], i.max[1]]),
            ([i.max[0], i.min[1]], [o.max[0], i.max[1]]),
        ];
        boxes
            .iter()
            .filter_map(|(lo, hi)| slab_hit(ray, [lo[0], lo[1], 0.0], [hi[0], hi[1], self.height]))
            .min_by(|a, b| a.0.total_cmp(&b.0))
    }
}

/// Entry distance and outward normal of a ray into an axis-aligned box, if it enters ahead.
fn slab_hit(ray: &Ray, lo: [f64; 3], hi: [f64; 3]) -> Option<(f64, Vector)> {
    let o = [ray.origin.x, ray.origin.y, ray.origin.z];
    let d = [ray.dir.x, ray.dir.y, ray.dir.z];
    let (mut near, mut far, mut axis) = (f64::NEG_INFINITY, f64::INFINITY, 0);
    for k in 0..3 {
        if d[k] == 0.0 {
            if o[k] < lo[k] || o[k] > hi[k] {
                return None;
            }
            continue;
        }
        let (a, b) = ((lo[k] - o[k]) / d[k], (hi[k] - o[k]) / d[k]);
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        if a > near {
            near = a;
            axis = k;
        }
        far = far.min(b);
    }
    if near > far || near < 0.0 {
        return None;
    }
    let mut n = [0.0; 3];
    n[axis] = -d[axis].signum();
    Some((near, Vector::new(n[0], n[1], n[2])))
}

/// Floor, walls and room of an arena.
#[derive(Clone, Debug, PartialEq)]
pub struct Shell {
    walls: Vec<Ring>,
    room: Rect,
    ceiling_m: f64,
    /// Each wall lies inside the next one's inner rectangle and the room holds them all, so that
    /// a ray from inside crosses them in order.
    nested: bool,
}

impl Shell {
    /// The shell of `arena` inside a room reaching `margin_m` beyond the floor, `height_m` high.
    pub fn new(arena: &Arena, margin_m: f64, height_m: f64) -> Self {
        let floor = Rect {
            min: [0.0, 0.0],
            max: [arena.floor.width_m, arena.floor.depth_m],
        };
        let walls = arena
            .walls()
            .map(|w| {
                let inner = floor.grown(w.gap_m);
                Ring {
                    inner,
                    outer: inner.grown(w.thickness_m),
                    height: w.height_m,
                }
            })
            .collect::<Vec<Ring>>();
        let room = floor.grown(margin_m);
        let holds = |outer: &Rect, inner: &Rect| {
            outer.min[0] <= inner.min[0]
                && outer.min[1] <= inner.min[1]
                && outer.max[0] >= inner.max[0]
                && outer.max[1] >= inner.max[1]
        };
        let nested = walls.windows(2).all(|w| holds(&w[1].inner, &w[0].outer))
            && walls.last().is_none_or(|w| holds(&room, &w.outer));
        Self {
            walls,
            room,
            ceiling_m: height_m,
            nested,
        }
    }

    /// The first shell surface along `ray` (unit direction); `None` only for rays leaving the room.
    #[inline]
    pub fn cast(&self, ray: &Ray) -> Option<ShellHit> {
        let o = ray.origin;
        let inside = self.walls.first().map_or(&self.room, |w| &w.inner);
        if self.nested && inside.contains(o) && (0.0..=self.ceiling_m).contains(&o.z) {
            Some(self.cast_from_inside(ray))
        } else {
            self.cast_from_anywhere(ray)
        }
    }

    /// The outermost wall's height, if the upright cylinder at `centre` of `radius` lies wholly
    /// outside it: from an eye inside that wall and below its top, only the cylinder's part above
    /// the top can be seen (a straight line between two points below the top stays below it).
    pub fn beyond_outer_wall(&self, centre: [f64; 2], radius: f64) -> Option<f64> {
        let wall = self.walls.last()?;
        let o = &wall.outer;
        let outside = centre[0] + radius < o.min[0]
            || centre[0] - radius > o.max[0]
            || centre[1] + radius < o.min[1]
            || centre[1] - radius > o.max[1];
        outside.then_some(wall.height)
    }

    /// Whether `eye` lies inside the outermost wall and below its top.
    pub fn below_outer_wall(&self, eye: Vector) -> bool {
        self.walls
            .last()
            .is_some_and(|w| w.inner.contains(eye) && eye.z < w.height)
    }

    /// Where a ray from `origin` descending along `dir` meets the floor, when both lie inside
    /// the innermost wall, so that no part of the shell comes between: distance and point.
    #[inline]
    pub fn open_floor(&self, origin: Vector, dir: Vector) -> Option<(f64, Vector)> {
        let inside = &self.walls.first()?.inner;
        if dir.z >= 0.0 || origin.z < 0.0 || !inside.contains(origin) {
            return None;
        }
        let t = -origin.z / dir.z;
        let point = origin + dir * t;
        inside.contains(point).then_some((t, point))
    }

    /// [`cast`](Self::cast) for a ray from inside the innermost wall, below the ceiling: it
    /// crosses the walls' rectangles one after the other, and the first stretch in which it meets
    /// the floor, the ceiling, a wall's face or a wall's top ends the walk at the curtains.
    #[inline]
    fn cast_from_inside(&self, ray: &Ray) -> ShellHit {
        let (o, d) = (ray.origin, ray.dir);
        let out = Outward::new(ray);
        let inverse_z = 1.0 / d.z;
        let plane = if d.z < 0.0 {
            ShellHit {
                distance: -o.z * inverse_z,
                normal: Vector::new(0.0, 0.0, 1.0),
                surface: ShellSurface::Floor,
            }
        } else {
            ShellHit {
                distance: if d.z > 0.0 {
                    (self.ceiling_m - o.z) * inverse_z
                } else {
                    f64::INFINITY
                },
                normal: Vector::new(0.0, 0.0, -1.0),
                surface: ShellSurface::Ceiling,
            }
        };
        for (k, ring) in self.walls.iter().enumerate() {
            let (t_in, side) = out.exit(&ring.inner);
            if plane.distance <= t_in {
                return plane;
            }
            // Still above the floor here, so at or below the top means the wall's face.
            if o.z + t_in * d.z <= ring.height {
                return ShellHit {
                    distance: t_in,
                    normal: out.inward_normal(side),
                    surface: ShellSurface::Wall(k),
                };
            }
            let (t_out, _) = out.exit(&ring.outer);
            if d.z < 0.0 {
                let t_top = (ring.height - o.z) * inverse_z;
                if t_top <= t_out {
                    return ShellHit {
                        distance: t_top,
                        normal: Vector::new(0.0, 0.0, 1.0),
                        surface: ShellSurface::Wall(k),
                    };
                }
            } else if plane.distance <= t_out {
                return plane;
            }
        }
        let (t_out, side) = out.exit(&self.room);
        if plane.distance <= t_out {
            return plane;
        }
        ShellHit {
            distance: t_out,
            normal: out.inward_normal(side),
            surface: ShellSurface::Curtain,
        }
    }

    /// [`cast`](Self::cast) for a ray from anywhere: every surface offered, the nearest kept.
    fn cast_from_anywhere(&self, ray: &Ray) -> Option<ShellHit> {
        let mut best: Option<ShellHit> = None;
        let mut offer = |distance: f64, normal: Vector, surface: ShellSurface| {
            if distance >= 0.0 && best.is_none_or(|b| distance < b.distance) {
                best = Some(ShellHit {
                    distance,
                    normal,
                    surface,
                });
            }
        };
        let (o, d) = (ray.origin, ray.dir);
        if d.z < 0.0 && o.z >= 0.0 {
            let t = -o.z / d.z;
            offer(t, Vector::new(0.0, 0.0, 1.0), ShellSurface::Floor);
        }
        let probe = Probe::new(ray);
        if d.z > 0.0 && o.z <= self.ceiling_m {
            offer(
                (self.ceiling_m - o.z) * probe.inverse[2],
                Vector::new(0.0, 0.0, -1.0),
                ShellSurface::Ceiling,
            );
        }
        for (k, ring) in self.walls.iter().enumerate() {
            // Rising from above a wall's top, a ray cannot meet it.
            if o.z > ring.height && d.z >= 0.0 {
                continue;
            }
            let hit = if ring.inner.contains(o) {
                ring.hit(&probe)
            } else {
                ring.hit_from_anywhere(ray)
            };
            if let Some((t, n)) = hit {
                offer(t, n, ShellSurface::Wall(k));
            }
        }
        if self.room.contains(o) {
            let (t, n) = self.room.exit(&probe);
            let z = o.z + t * d.z;
            if (0.0..=self.ceiling_m).contains(&z) {
                offer(t, n, ShellSurface::Curtain);
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vswarm_spec::{Floor, Wall};

    fn arena() -> Arena {
        let wall = |gap_m: f64, height_m: f64| Wall {
            height_m,
            thickness_m: 0.02,
            gap_m,
            ir_reflectivity: 0.5,
            colour: [0.5; 3],
        };
        Arena {
            name: "test".into(),
            floor: Floor {
                width_m: 4.0,
                depth_m: 2.0,
                colour: [0.5; 3],
            },
            inner_wall: Some(wall(0.0, 0.08)),
            outer_wall: Some(wall(0.5, 0.4)),
        }
    }

    fn ray(origin: [f64; 3], dir: [f64; 3]) -> Ray {
        Ray::new(
            Vector::new(origin[0], origin[1], origin[2]),
            Vector::new(dir[0], dir[1], dir[2]).normalize(),
        )
    }

    #[test]
    fn rays_find_floor_walls_tops_curtains_and_ceiling() {
        let shell = Shell::new(&arena(), 2.0, 3.0);
        let eye = [1.0, 1.0, 0.19];
        let cases = [
            // Straight down, level towards +x: the outer wall (over the 8 cm wall), straight up.
            ([0.0, 0.0, -1.0], ShellSurface::Floor, 0.19),
            ([1.0, 0.0, 0.0], ShellSurface::Wall(1), 3.5),
            ([0.0, 0.0, 1.0], ShellSurface::Ceiling, 2.81),
            // Down to the inner wall's face at x = 4 (3 m away, 0.05 m high).
            ([3.0, 0.0, -0.14], ShellSurface::Wall(0), 3.0032),
            // Up over the outer wall to the curtain at x = 6.
            ([1.0, 0.0, 0.1], ShellSurface::Curtain, 5.0249),
        ];
        for (dir, surface, distance) in cases {
            let hit = shell.cast(&ray(eye, dir)).unwrap();
            assert_eq!(hit.surface, surface, "{dir:?}");
            assert!((hit.distance - distance).abs() < 1e-3, "{dir:?}: {hit:?}");
        }
        // Descending onto the inner wall's top (z = 0.08 between x = 4 and 4.02).
        let top = shell.cast(&ray(eye, [3.01, 0.0, -0.11])).unwrap();
        assert_eq!(top.surface, ShellSurface::Wall(0));
        assert_eq!(top.normal, Vector::new(0.0, 0.0, 1.0));
    }

    #[test]
    fn the_walk_from_inside_agrees_with_offering_every_surface() {
        let shell = Shell::new(&arena(), 2.0, 3.0);
        assert!(shell.nested);
        let mut surfaces = std::collections::BTreeSet::new();
        for (e, eye) in [[0.7, 1.3, 0.19], [3.9, 0.05, 0.02], [2.0, 1.0, 2.9]]
            .iter()
            .enumerate()
        {
            for k in 0..4000 {
                let a = k as f64 * 0.0137 + e as f64;
                let dir = [a.cos(), a.sin(), -0.6 + 1.2 * ((k * 7) % 31) as f64 / 31.0];
                let r = ray(*eye, dir);
                let (walk, every) = (shell.cast_from_inside(&r), shell.cast_from_anywhere(&r));
                let every = every.expect("a ray from inside meets the shell");
                assert_eq!(walk.surface, every.surface, "{eye:?} {dir:?}");
                assert!(
                    (walk.distance - every.distance).abs() < 1e-9,
                    "{eye:?} {dir:?}"
                );
                assert_eq!(walk.normal, every.normal, "{eye:?} {dir:?}");
                surfaces.insert(format!("{:?}", walk.surface));
            }
        }
        assert_eq!(surfaces.len(), 5, "{surfaces:?}");
    }

    #[test]
    fn the_closed_form_agrees_with_boxes_from_inside() {
        let shell = Shell::new(&arena(), 2.0, 3.0);
        let eye = [0.7, 1.3, 0.19];
        for k in 0..2000 {
            let a = k as f64 * 0.0137;
            let dir = [a.cos(), a.sin(), -0.2 + 0.3 * ((k * 7) % 13) as f64 / 13.0];
            let r = ray(eye, dir);
            for ring in &shell.walls {
                let (fast, boxes) = (ring.hit(&Probe::new(&r)), ring.hit_from_anywhere(&r));
                assert_eq!(fast.is_some(), boxes.is_some(), "{dir:?}");
                if let (Some(f), Some(b)) = (fast, boxes) {
                    assert!((f.0 - b.0).abs() < 1e-9, "{dir:?}: {f:?} vs {b:?}");
                }
            }
        }
    }
}
