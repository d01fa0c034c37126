//! A heterogeneous smoke field on a voxel grid, loadable from a CSV file.

use super::{MediumSegment, SmokeField, SmokeState};
use crate::timeline::csv_rows;
use crate::{SimError, Timeline, ZERO_CELSIUS_K};
use glam::DVec3;
use pipeline::{GridSpec, Point3, traverse_segment};

/// Smoke given voxel by voxel: constant mass concentration and temperature in each voxel,
/// scaled over time by a dimensionless `scale` timeline. Optical depth is the exact sum over
/// the voxels a segment crosses (3D DDA).
#[derive(Clone, Debug, PartialEq)]
pub struct VoxelGridSmoke {
    /// The grid.
    pub grid: GridSpec,
    /// Mass concentration per voxel (linear index of [`GridSpec::linear`]), g/m^3.
    pub mass: Vec<f64>,
    /// Gas temperature per voxel, K.
    pub temperature: Vec<f64>,
    /// Multiplier of every concentration over time.
    pub scale: Timeline,
    /// Air temperature outside the grid, K.
    pub ambient_k: f64,
}

impl VoxelGridSmoke {
    /// Parses a grid file: a header `ix,iy,iz,mass_concentration_mg_m3,temperature_c` then one
    /// row per voxel that holds smoke; unlisted voxels are clear and at ambient temperature.
    /// Errors name the file, line and field.
    pub fn parse_csv(
        text: &str,
        source_name: &str,
        grid: GridSpec,
        ambient_k: f64,
        scale: Timeline,
    ) -> Result<Self, SimError> {
        let err = |line: usize, message: String| SimError::DataFile {
            source_name: source_name.to_string(),
            line,
            message,
        };
        const HEADER: [&str; 5] = ["ix", "iy", "iz", "mass_concentration_mg_m3", "temperature_c"];
        let mut mass = vec![0.0; grid.len()];
        let mut temperature = vec![ambient_k; grid.len()];
        let mut seen_header = false;
        for (line_no, fields) in csv_rows(text) {
            if !seen_header {
                if fields != HEADER {
                    return Err(err(line_no, format!("header must be '{}'", HEADER.join(","))));
                }
                seen_header = true;
                continue;
            }
            if fields.len() != 5 {
                return Err(err(line_no, format!("expected 5 fields, found {}", fields.len())));
            }
            let mut index = [0usize; 3];
            for a in 0..3 {
                let i: usize = fields[a].parse().map_err(|_| {
                    err(
                        line_no,
                        format!("field {}: '{}' is not a voxel index", HEADER[a], fields[a]),
                    )
                })?;
                if i >= grid.dims[a] {
                    return Err(err(
                        line_no,
                        format!(
                            "field {}: {i} is outside the grid (size {})",
                            HEADER[a], grid.dims[a]
                        ),
                    ));
                }
                index[a] = i;
            }
            let m: f64 = fields[3].parse().map_err(|_| {
                err(
                    line_no,
                    format!("field {}: '{}' is not a number", HEADER[3], fields[3]),
                )
            })?;
            if !(m.is_finite() && m >= 0.0) {
                return Err(err(
                    line_no,
                    format!("field {}: {m} must be a finite number >= 0", HEADER[3]),
                ));
            }
            let t: f64 = fields[4].parse().map_err(|_| {
                err(
                    line_no,
                    format!("field {}: '{}' is not a number", HEADER[4], fields[4]),
                )
            })?;
            if !(t.is_finite() && t > -ZERO_CELSIUS_K) {
                return Err(err(
                    line_no,
                    format!("field {}: {t} is not a physical temperature", HEADER[4]),
                ));
            }
            let li = grid.linear(index);
            mass[li] = m / 1000.0;
            temperature[li] = t + ZERO_CELSIUS_K;
        }
        if !seen_header {
            return Err(err(1, "empty grid file".into()));
        }
        Ok(Self {
            grid,
            mass,
            temperature,
            scale,
            ambient_k,
        })
    }
}

struct VoxelGridState<'a> {
    field: &'a VoxelGridSmoke,
    scale: f64,
}

impl SmokeState for VoxelGridState<'_> {
    fn mass_concentration(&self, p: DVec3) -> f64 {
        self.field
            .grid
            .index_of(Point3::from(p))
            .map_or(0.0, |i| self.scale * self.field.mass[self.field.grid.linear(i)])
    }
    fn gas_temperature(&self, p: DVec3) -> f64 {
        self.field
            .grid
            .index_of(Point3::from(p))
            .map_or(self.field.ambient_k, |i| {
                self.field.temperature[self.field.grid.linear(i)]
            })
    }
    fn mass_path(&self, from: DVec3, to: DVec3) -> f64 {
        let mut sum = 0.0;
        traverse_segment(
            &self.field.grid,
            Point3::from(from),
            Point3::from(to),
            |i, s0, s1| {
                sum += self.field.mass[self.field.grid.linear(i)] * (s1 - s0);
            },
        );
        self.scale * sum
    }
    fn for_each_segment(&self, from: DVec3, to: DVec3, visit: &mut dyn FnMut(MediumSegment)) {
        traverse_segment(
            &self.field.grid,
            Point3::from(from),
            Point3::from(to),
            |i, s0, s1| {
                let m = self.scale * self.field.mass[self.field.grid.linear(i)];
                if m > 0.0 {
                    visit(MediumSegment {
                        s_start: s0,
                        s_end: s1,
                        mass_concentration: m,
                        temperature_k: Some(self.field.temperature[self.field.grid.linear(i)]),
                    });
                }
            },
        );
    }
}

impl SmokeField for VoxelGridSmoke {
    /// A grid carries its own structure: the turbulence argument is ignored.
    fn at_with<'a>(&'a self, t: f64, _: Option<super::TurbulenceAt<'a>>) -> Box<dyn SmokeState + 'a> {
        Box::new(VoxelGridState {
            field: self,
            scale: self.scale.value_at(t).max(0.0),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: a grid file loads, and the mass path sums voxel pieces exactly.
    #[test]
    fn grid_file_and_exact_mass_path() {
        let grid = GridSpec::cubic(Point3::new(0.0, 0.0, 0.0), 0.5, [4, 1, 1]).unwrap();
        let text = "ix,iy,iz,mass_concentration_mg_m3,temperature_c\n1,0,0,100,50\n2,0,0,300,60\n";
        let g = VoxelGridSmoke::parse_csv(text, "g.csv", grid, 293.15, Timeline::constant(2.0)).unwrap();
        let s = g.at(0.0);
        let m = s.mass_path(DVec3::new(0.25, 0.25, 0.25), DVec3::new(1.75, 0.25, 0.25));
        // 0.5 m of 0.1 g/m^3 and 0.5 m of 0.3 g/m^3, doubled by the scale.
        assert!((m - 2.0 * (0.05 + 0.15)).abs() < 1e-12);
        assert!((s.gas_temperature(DVec3::new(1.2, 0.2, 0.2)) - 333.15).abs() < 1e-9);
        assert_eq!(s.gas_temperature(DVec3::new(9.0, 0.0, 0.0)), 293.15);
    }

    /// Property: bad rows are rejected with file, line and field.
    #[test]
    fn bad_grid_rows_are_rejected() {
        let grid = GridSpec::cubic(Point3::origin(), 0.5, [2, 2, 2]).unwrap();
        let h = "ix,iy,iz,mass_concentration_mg_m3,temperature_c\n";
        let e = |body: &str| {
            VoxelGridSmoke::parse_csv(
                &format!("{h}{body}"),
                "g.csv",
                grid,
                293.0,
                Timeline::constant(1.0),
            )
            .unwrap_err()
            .to_string()
        };
        assert_eq!(
            e("0,0,5,1,20\n"),
            "g.csv:2: field iz: 5 is outside the grid (size 2)"
        );
        assert_eq!(
            e("0,0,0,-1,20\n"),
            "g.csv:2: field mass_concentration_mg_m3: -1 must be a finite number >= 0"
        );
        assert!(e("0,0,0,NaN,20\n").contains("mass_concentration_mg_m3"));
        assert!(e("0,x,0,1,20\n").contains("field iy"));
    }
}
