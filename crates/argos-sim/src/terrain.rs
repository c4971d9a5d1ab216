//! The ground: flat, an inclined plane, steps, or a heightfield. The foot sphere is tested
//! against it with [`Terrain::contact`], which returns the penetration depth along the local
//! surface normal.

use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};

/// Geometry of one sphere–terrain contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactGeometry {
    /// Penetration depth along `normal` \[m\], > 0 when touching.
    pub depth: f64,
    /// Unit surface normal, pointing out of the ground.
    pub normal: Vector3<f64>,
    /// Deepest point of the sphere, `centre − r·normal` \[m\].
    pub point: Vector3<f64>,
}

/// The ground under the robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Terrain {
    /// A horizontal plane z = height.
    Flat {
        /// Height \[m\].
        height: f64,
    },
    /// An inclined plane through (0, 0, height) rising at `slope` towards `heading`.
    Plane {
        /// Height at the world origin \[m\].
        height: f64,
        /// Inclination \[rad\], |slope| < π/2.
        slope: f64,
        /// Direction of steepest ascent in the x-y plane, from +x towards +y \[rad\].
        heading: f64,
    },
    /// Steps along `heading`: with s the distance along heading, the height is `heights[i]` for
    /// `edges[i-1] ≤ s < edges[i]`. Treads and risers are both contact surfaces.
    Steps {
        /// Direction the steps run, in the x-y plane \[rad\].
        heading: f64,
        /// Step edge positions along the heading \[m\], increasing.
        edges: Vec<f64>,
        /// Heights \[m\]: one more than edges.
        heights: Vec<f64>,
    },
    /// A heightfield on a regular grid, bilinear between samples, the edge value outside.
    Heightfield {
        /// World x, y of sample (0, 0) \[m\].
        origin: [f64; 2],
        /// Grid spacing \[m\].
        cell: f64,
        /// Heights \[m\], `heights[iy][ix]`, at least 2 × 2.
        heights: Vec<Vec<f64>>,
    },
}

impl Default for Terrain {
    fn default() -> Self {
        Terrain::Flat { height: 0.0 }
    }
}

fn bad(reason: impl Into<String>) -> SimError {
    SimError::Config {
        field: "terrain".into(),
        reason: reason.into(),
    }
}

fn plane_contact(
    centre: &Vector3<f64>,
    radius: f64,
    normal: Vector3<f64>,
    on_plane: Vector3<f64>,
) -> Option<ContactGeometry> {
    let d = normal.dot(&(centre - on_plane));
    let depth = radius - d;
    (depth > 0.0).then(|| ContactGeometry {
        depth,
        normal,
        point: centre - normal * radius,
    })
}

impl Terrain {
    /// Checks the terrain's parameters.
    pub fn validate(&self) -> Result<()> {
        match self {
            Terrain::Flat { height } => {
                if !height.is_finite() {
                    return Err(bad("flat height must be finite"));
                }
            }
            Terrain::Plane {
                height,
                slope,
                heading,
            } => {
                if ![height, slope, heading].iter().all(|v| v.is_finite()) || slope.abs() >= 1.5 {
                    return Err(bad("plane values must be finite with |slope| < 1.5 rad"));
                }
            }
            Terrain::Steps {
                heading,
                edges,
                heights,
            } => {
                if heights.len() != edges.len() + 1 {
                    return Err(bad(format!(
                        "steps need one more height than edges ({} edges, {} heights)",
                        edges.len(),
                        heights.len()
                    )));
                }
                if !heading.is_finite() || !edges.iter().chain(heights).all(|v| v.is_finite()) {
                    return Err(bad("steps values must be finite"));
                }
                if edges.windows(2).any(|w| w[1] <= w[0]) {
                    return Err(bad("step edges must increase"));
                }
            }
            Terrain::Heightfield {
                origin,
                cell,
                heights,
            } => {
                if !(cell.is_finite() && *cell > 0.0 && origin.iter().all(|v| v.is_finite())) {
                    return Err(bad("heightfield cell must be positive and origin finite"));
                }
                let nx = heights.first().map(|r| r.len()).unwrap_or(0);
                if heights.len() < 2 || nx < 2 || heights.iter().any(|r| r.len() != nx) {
                    return Err(bad(
                        "heightfield must be a rectangular grid of at least 2 × 2",
                    ));
                }
                if !heights.iter().flatten().all(|v| v.is_finite()) {
                    return Err(bad("heightfield heights must be finite"));
                }
            }
        }
        Ok(())
    }

    /// A heightfield from a 2-D array of heights (`heights[iy][ix]`), validated.
    pub fn heightfield(origin: [f64; 2], cell: f64, heights: Vec<Vec<f64>>) -> Result<Terrain> {
        let t = Terrain::Heightfield {
            origin,
            cell,
            heights,
        };
        t.validate()?;
        Ok(t)
    }

    /// Ground height at (x, y) \[m\] (for steps: the tread under the point).
    pub fn height(&self, x: f64, y: f64) -> f64 {
        match self {
            Terrain::Flat { height } => *height,
            Terrain::Plane {
                height,
                slope,
                heading,
            } => {
                let s = x * heading.cos() + y * heading.sin();
                height + s * slope.tan()
            }
            Terrain::Steps {
                heading,
                edges,
                heights,
            } => {
                let s = x * heading.cos() + y * heading.sin();
                heights[edges.partition_point(|&e| e <= s)]
            }
            Terrain::Heightfield { .. } => self.heightfield_sample(x, y).0,
        }
    }

    /// Height and gradient (∂h/∂x, ∂h/∂y) of a heightfield at (x, y).
    fn heightfield_sample(&self, x: f64, y: f64) -> (f64, Vector2<f64>) {
        let Terrain::Heightfield {
            origin,
            cell,
            heights,
        } = self
        else {
            unreachable!("only called on heightfields")
        };
        let (ny, nx) = (heights.len(), heights[0].len());
        let fx = ((x - origin[0]) / cell).clamp(0.0, (nx - 1) as f64);
        let fy = ((y - origin[1]) / cell).clamp(0.0, (ny - 1) as f64);
        let ix = (fx.floor() as usize).min(nx - 2);
        let iy = (fy.floor() as usize).min(ny - 2);
        let (tx, ty) = (fx - ix as f64, fy - iy as f64);
        let (h00, h10, h01, h11) = (
            heights[iy][ix],
            heights[iy][ix + 1],
            heights[iy + 1][ix],
            heights[iy + 1][ix + 1],
        );
        let h = h00 * (1.0 - tx) * (1.0 - ty)
            + h10 * tx * (1.0 - ty)
            + h01 * (1.0 - tx) * ty
            + h11 * tx * ty;
        // Outside the grid the height is the edge value: no slope across the boundary.
        let inside_x = (x - origin[0]) / cell > 0.0 && (x - origin[0]) / cell < (nx - 1) as f64;
        let inside_y = (y - origin[1]) / cell > 0.0 && (y - origin[1]) / cell < (ny - 1) as f64;
        let dx = if inside_x {
            ((h10 - h00) * (1.0 - ty) + (h11 - h01) * ty) / cell
        } else {
            0.0
        };
        let dy = if inside_y {
            ((h01 - h00) * (1.0 - tx) + (h11 - h10) * tx) / cell
        } else {
            0.0
        };
        (h, Vector2::new(dx, dy))
    }

    /// Contact of a sphere of `radius` centred at `centre` with the ground, if it penetrates.
    pub fn contact(&self, centre: &Vector3<f64>, radius: f64) -> Option<ContactGeometry> {
        match self {
            Terrain::Flat { height } => plane_contact(
                centre,
                radius,
                Vector3::z(),
                Vector3::new(0.0, 0.0, *height),
            ),
            Terrain::Plane {
                height,
                slope,
                heading,
            } => {
                let (ss, cs) = slope.sin_cos();
                let n = Vector3::new(-ss * heading.cos(), -ss * heading.sin(), cs);
                plane_contact(centre, radius, n, Vector3::new(0.0, 0.0, *height))
            }
            Terrain::Heightfield { .. } => {
                let (h, g) = self.heightfield_sample(centre.x, centre.y);
                let n = Vector3::new(-g.x, -g.y, 1.0).normalize();
                plane_contact(centre, radius, n, Vector3::new(centre.x, centre.y, h))
            }
            Terrain::Steps {
                heading,
                edges,
                heights,
            } => {
                let dir = Vector2::new(heading.cos(), heading.sin());
                let s = centre.x * dir.x + centre.y * dir.y;
                let z = centre.z;
                // Closest point of the staircase profile in the (s, z) plane: treads and risers.
                let mut best = (f64::INFINITY, 0.0, 0.0);
                let mut consider = |ps: f64, pz: f64| {
                    let d2 = (s - ps).powi(2) + (z - pz).powi(2);
                    if d2 < best.0 {
                        best = (d2, ps, pz);
                    }
                };
                for (i, &h) in heights.iter().enumerate() {
                    let lo = if i == 0 {
                        f64::NEG_INFINITY
                    } else {
                        edges[i - 1]
                    };
                    let hi = if i == edges.len() {
                        f64::INFINITY
                    } else {
                        edges[i]
                    };
                    consider(s.clamp(lo, hi), h);
                }
                for (i, &e) in edges.iter().enumerate() {
                    let (a, b) = (
                        heights[i].min(heights[i + 1]),
                        heights[i].max(heights[i + 1]),
                    );
                    consider(e, z.clamp(a, b));
                }
                let (d2, ps, pz) = best;
                let dist = d2.sqrt();
                let inside = z < self.height(centre.x, centre.y);
                let (depth, n2) = if dist < 1e-12 {
                    (radius, Vector2::new(0.0, 1.0))
                } else if inside {
                    (radius + dist, Vector2::new(ps - s, pz - z) / dist)
                } else {
                    (radius - dist, Vector2::new(s - ps, z - pz) / dist)
                };
                if depth <= 0.0 {
                    return None;
                }
                let normal = Vector3::new(n2.x * dir.x, n2.x * dir.y, n2.y);
                Some(ContactGeometry {
                    depth,
                    normal,
                    point: centre - normal * radius,
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_and_plane_depths() {
        let t = Terrain::Flat { height: 0.1 };
        let c = t.contact(&Vector3::new(1.0, 2.0, 0.12), 0.035).unwrap();
        assert!((c.depth - 0.015).abs() < 1e-12 && c.normal == Vector3::z());
        assert!(t.contact(&Vector3::new(0.0, 0.0, 0.2), 0.035).is_none());
        // 10° slope rising along +y: the normal leans towards −y.
        let p = Terrain::Plane {
            height: 0.0,
            slope: 10f64.to_radians(),
            heading: std::f64::consts::FRAC_PI_2,
        };
        let h = p.height(0.0, 1.0);
        assert!((h - 10f64.to_radians().tan()).abs() < 1e-12);
        let c = p.contact(&Vector3::new(0.0, 1.0, h + 0.03), 0.035).unwrap();
        assert!(c.normal.y < 0.0 && (c.normal.norm() - 1.0).abs() < 1e-12);
        assert!((c.depth - (0.035 - 0.03 * 10f64.to_radians().cos())).abs() < 1e-12);
    }

    #[test]
    fn steps_have_treads_and_risers() {
        let t = Terrain::Steps {
            heading: 0.0,
            edges: vec![1.0],
            heights: vec![0.0, 0.1],
        };
        assert!(t.validate().is_ok());
        assert_eq!(t.height(0.5, 0.0), 0.0);
        assert_eq!(t.height(1.5, 0.0), 0.1);
        // Against the riser from the low side: normal points back along −x.
        let c = t.contact(&Vector3::new(0.98, 0.0, 0.05), 0.035).unwrap();
        assert!((c.depth - 0.015).abs() < 1e-12 && (c.normal - -Vector3::x()).norm() < 1e-12);
        // On the upper tread.
        let c = t.contact(&Vector3::new(1.5, 0.0, 0.13), 0.035).unwrap();
        assert!((c.depth - 0.005).abs() < 1e-12 && (c.normal - Vector3::z()).norm() < 1e-12);
        assert!(
            Terrain::Steps {
                heading: 0.0,
                edges: vec![1.0],
                heights: vec![0.0]
            }
            .validate()
            .is_err()
        );
    }

    #[test]
    fn heightfield_interpolates_and_tilts_the_normal() {
        // A ramp rising 0.1 m per 1 m along x.
        let rows: Vec<Vec<f64>> = (0..3)
            .map(|_| (0..5).map(|i| 0.1 * i as f64).collect())
            .collect();
        let t = Terrain::heightfield([0.0, 0.0], 1.0, rows).unwrap();
        assert!((t.height(1.5, 0.7) - 0.15).abs() < 1e-12);
        let c = t.contact(&Vector3::new(1.5, 0.7, 0.16), 0.035).unwrap();
        let n = Vector3::new(-0.1, 0.0, 1.0).normalize();
        assert!((c.normal - n).norm() < 1e-12);
        assert!(Terrain::heightfield([0.0, 0.0], 1.0, vec![vec![0.0, 1.0]]).is_err());
        assert!(Terrain::heightfield([0.0, 0.0], -1.0, vec![vec![0.0; 2]; 2]).is_err());
    }
}
