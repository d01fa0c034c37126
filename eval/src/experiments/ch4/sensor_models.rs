//! Figures 47 and 53-55: the sensor models as the fusion applies them, on a row of fine voxels
//! along one ray (computed by the models themselves, not drawn from their formulas).

use crate::EvalError;
use crate::figures::{Panel, Series, line_chart};
use crate::output::ExperimentOutput;
use pipeline::Point3;
use pipeline::fusion::{FusionSpace, LevelSpec, LidarSensorModel, LwirSensorModel};
use pipeline::stereo::{StereoCloud, StereoPoint};

/// Voxel edge of the row the models are applied to, m (fine, to show their shape).
const ROW_VOXEL_M: f64 = 0.005;

/// A row of voxels along +x from 0 to `length_m`, and the centre of its voxel at `x`.
fn row(length_m: f64, voxel_m: f64) -> Result<FusionSpace, EvalError> {
    FusionSpace::new(&[LevelSpec {
        voxel_size: voxel_m,
        lo: Point3::new(0.0, 0.0, 0.0),
        hi: Point3::new(length_m, voxel_m, voxel_m),
    }])
    .map_err(|e| EvalError::Usage(format!("sensor model figure: {e}")))
}

/// The occupied and free evidence of each voxel of the row, as (x, occupied, free).
fn along(space: &FusionSpace, map: &pipeline::fusion::EvidenceMap) -> Vec<(f64, f64, f64)> {
    let grid = &space.levels()[0];
    (0..grid.dims[0])
        .map(|ix| {
            let li = grid.linear([ix, 0, 0]);
            let (lo, hi) = grid.voxel_bounds([ix, 0, 0]);
            (
                0.5 * (lo[0] + hi[0]),
                f64::from(map.occupied[0][li]),
                f64::from(map.free[0][li]),
            )
        })
        .collect()
}

/// Writes figure 47, the seed's sample sensor model (section 4.2.2.1: evidence against distance
/// to and beyond the nominal return): the basic probability assignments of each voxel along the
/// ray of one low-attenuation LIDAR return, `S_Occ`, `S_F` and the ignorance
/// `S_{Occ,F} = 1 - (S_Occ + S_F)` (seed eq. 12), as the fusion's own LIDAR model gives them.
fn write_figure47(row: &[(f64, f64, f64)], return_m: f64, out: &ExperimentOutput) -> Result<(), EvalError> {
    let rows: Vec<Vec<Option<f64>>> = row
        .iter()
        .map(|&(x, o, f)| vec![Some(x), Some(o), Some(f), Some(1.0 - o - f)])
        .collect();
    out.write_csv(
        "figure47_sensor_model.csv",
        &["distance_m", "s_occ", "s_f", "s_occ_f"],
        &rows,
    )?;
    let series = |name: &str, k: usize, color: usize| Series {
        name: name.into(),
        points: rows
            .iter()
            .filter_map(|r| Some((r[0]?, r[k]?)))
            .filter(|(x, _)| (return_m - 0.2..=return_m + 0.2).contains(x))
            .collect(),
        color,
        ..Default::default()
    };
    line_chart(
        &out.path("figure47_sensor_model.png"),
        &[Panel {
            title: format!(
                "LIDAR sensor model, one low-attenuation return at {return_m} m ({} mm voxels; the CSV holds the whole ray)",
                ROW_VOXEL_M * 1000.0
            ),
            x_label: "distance along the ray (m)".into(),
            y_label: "basic probability assignment".into(),
            series: vec![
                series("S_Occ (occupied)", 1, 0),
                series("S_F (free)", 2, 1),
                series("S_{Occ,F} (ignorance)", 3, 2),
            ],
            // Headroom above the free and ignorance levels for the legend.
            y_range: Some((0.0, 1.4)),
            ..Default::default()
        }],
        1,
        1,
        (900, 420),
    )
}

/// Writes figures 47 and 53 (the LIDAR model for a return at 2.002 m) and figures 54-55 (the
/// LWIR model's occupied evidence against distance, cost and points, and its free evidence).
pub fn write_sensor_model_figures(
    lidar: &LidarSensorModel,
    lwir: &LwirSensorModel,
    out: &ExperimentOutput,
) -> Result<(), EvalError> {
    write_lidar_model_figures(lidar, out)?;
    write_lwir_model_figures(lwir, out)
}

/// Figures 47 and 53: one low-attenuation and one high-attenuation LIDAR return at 2.002 m.
fn write_lidar_model_figures(lidar: &LidarSensorModel, out: &ExperimentOutput) -> Result<(), EvalError> {
    let space = row(2.4, ROW_VOXEL_M)?;
    let origin = Point3::new(0.0, 0.5 * ROW_VOXEL_M, 0.5 * ROW_VOXEL_M);
    let target = Point3::new(2.002, origin.y, origin.z);
    let low = along(&space, &lidar.apply(&space, origin, &[target], &[]).0);
    let high = along(&space, &lidar.apply(&space, origin, &[], &[target]).0);
    write_figure47(&low, target[0], out)?;
    let rows: Vec<Vec<Option<f64>>> = low
        .iter()
        .zip(&high)
        .map(|(l, h)| vec![Some(l.0), Some(l.1), Some(l.2), Some(h.2)])
        .collect();
    out.write_csv(
        "figure53_lidar_sensor_model.csv",
        &["distance_m", "occupied_low", "free_low", "free_high"],
        &rows,
    )?;
    let series = |name: &str, pts: Vec<(f64, f64)>, color: usize| Series {
        name: name.into(),
        points: pts,
        color,
        ..Default::default()
    };
    let near = |p: &(f64, f64, f64)| p.0 >= 1.9 && p.0 <= 2.1;
    line_chart(
        &out.path("figure53_lidar_sensor_model.png"),
        &[
            Panel {
                title: format!(
                    "(a) occupied, return at 2.002 m, {} mm voxels",
                    ROW_VOXEL_M * 1000.0
                ),
                x_label: "distance along the ray (m)".into(),
                y_label: "evidence".into(),
                series: vec![series(
                    "low-attenuation",
                    low.iter().filter(|p| near(p)).map(|p| (p.0, p.1)).collect(),
                    0,
                )],
                y_range: Some((0.0, 1.0)),
                ..Default::default()
            },
            Panel {
                title: "(b) free space".into(),
                x_label: "distance along the ray (m)".into(),
                y_label: "evidence".into(),
                series: vec![
                    series("low-attenuation", low.iter().map(|p| (p.0, p.2)).collect(), 0),
                    series("high-attenuation", high.iter().map(|p| (p.0, p.2)).collect(), 1),
                ],
                y_range: Some((0.0, 1.05)),
                ..Default::default()
            },
        ],
        1,
        2,
        (1100, 420),
    )
}

/// Figures 54-55: the LWIR model's peak occupied evidence of one point against distance, cost
/// and points, and its free evidence along the ray.
fn write_lwir_model_figures(lwir: &LwirSensorModel, out: &ExperimentOutput) -> Result<(), EvalError> {
    let sweeps = LwirSweeps::of(lwir)?;
    sweeps.write_csv(out)?;
    sweeps.draw(out)
}

/// The LWIR sensor model's evidence over the sweeps of figures 54 and 55.
struct LwirSweeps {
    /// Largest occupied evidence of one point against its distance, m.
    by_distance: Vec<(f64, f64)>,
    /// ... against its matching cost.
    by_cost: Vec<(f64, f64)>,
    /// ... against the number of points in the voxel.
    by_points: Vec<(f64, f64)>,
    /// Free evidence along the ray before 1, 2 and 4 points at 3 m.
    free: Vec<(usize, Vec<(f64, f64)>)>,
}

impl LwirSweeps {
    /// The sweeps on a 5-cm row of voxels, for the chapter 4 A35 pair's disparities.
    fn of(lwir: &LwirSensorModel) -> Result<Self, EvalError> {
        // Figure 54: the LWIR model's peak occupied evidence of one point.
        let voxel = 0.05;
        let lwir_space = row(12.0, voxel)?;
        let cam = Point3::new(0.0, 0.5 * voxel, 0.5 * voxel);
        let point = |x: f64, d: f32, cost: f32| StereoPoint {
            position: Point3::new(x, cam.y, cam.z),
            disparity: d,
            cost,
            row: 0,
            col: 0,
        };
        let peak = |points: Vec<StereoPoint>| -> f64 {
            let (map, _) = lwir.apply(&lwir_space, &StereoCloud { points, origin: cam });
            f64::from(map.occupied[0].iter().cloned().fold(0.0_f32, f32::max))
        };
        // The A35 pair of chapter 4 (hallway-large-scale.toml): f = 9 mm / 25 um = 360 px, baseline 0.168 m.
        let fb = 360.0 * 0.168;
        let by_distance: Vec<(f64, f64)> = (4..=60)
            .map(|d| {
                let d = d as f32;
                let r = fb / f64::from(d);
                (r, peak(vec![point(r, d, 200.0)]))
            })
            .collect();
        let by_cost: Vec<(f64, f64)> = (0..=40)
            .map(|k| {
                let c = 25.0 * k as f32;
                (f64::from(c), peak(vec![point(3.0, (fb / 3.0) as f32, c)]))
            })
            .collect();
        let by_points: Vec<(f64, f64)> = (1..=12)
            .map(|n| {
                let d = (fb / 3.0) as f32;
                (n as f64, peak((0..n).map(|_| point(3.0, d, 200.0)).collect()))
            })
            .collect();
        // Figure 55: free evidence along the ray before 1, 2 and 4 points at 3 m.
        let free_for = |n: usize| -> Vec<(f64, f64)> {
            let d = (fb / 3.0) as f32;
            let (map, _) = lwir.apply(
                &lwir_space,
                &StereoCloud {
                    points: (0..n).map(|_| point(3.0, d, 200.0)).collect(),
                    origin: cam,
                },
            );
            along(&lwir_space, &map)
                .into_iter()
                .filter(|p| p.0 <= 4.0)
                .map(|p| (p.0, p.2))
                .collect()
        };
        let free = [1usize, 2, 4].iter().map(|&n| (n, free_for(n))).collect();
        Ok(Self {
            by_distance,
            by_cost,
            by_points,
            free,
        })
    }

    /// `figures54_55_lwir_sensor_model.csv`: every sweep's points.
    fn write_csv(&self, out: &ExperimentOutput) -> Result<(), EvalError> {
        let mut csv_rows = Vec::new();
        for (x, y) in &self.by_distance {
            csv_rows.push(vec![
                "distance_m".to_string(),
                format!("{x:.4}"),
                format!("{y:.5}"),
            ]);
        }
        for (x, y) in &self.by_cost {
            csv_rows.push(vec!["cost".to_string(), format!("{x:.1}"), format!("{y:.5}")]);
        }
        for (x, y) in &self.by_points {
            csv_rows.push(vec!["points".to_string(), format!("{x:.0}"), format!("{y:.5}")]);
        }
        for (n, pts) in &self.free {
            for (x, y) in pts {
                csv_rows.push(vec![
                    format!("free_{n}_points_distance_m"),
                    format!("{x:.4}"),
                    format!("{y:.5}"),
                ]);
            }
        }
        out.write_text_csv(
            "figures54_55_lwir_sensor_model.csv",
            &["sweep", "x", "evidence"],
            &csv_rows,
        )
    }

    /// Figure 54 (three sweeps of the occupied evidence) and 55 (the free evidence).
    fn draw(self, out: &ExperimentOutput) -> Result<(), EvalError> {
        let Self {
            by_distance,
            by_cost,
            by_points,
            free,
        } = self;
        let one = |title: &str, x_label: &str, pts: Vec<(f64, f64)>| Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: "largest occupied evidence".into(),
            series: vec![Series {
                name: String::new(),
                points: pts,
                color: 0,
                markers: true,
                thin: false,
            }],
            y_range: Some((0.0, 1.0)),
            ..Default::default()
        };
        line_chart(
            &out.path("figures54_55_lwir_sensor_model.png"),
            &[
                one(
                    "(54a) one point, cost 200: evidence spreads with distance",
                    "distance (m), whole disparities of f B = 60.5 px m",
                    by_distance,
                ),
                one(
                    "(54b) one point at 3 m: higher cost, more evidence",
                    "matching cost",
                    by_cost,
                ),
                one(
                    "(54c) points at 3 m, cost 200: more points, more evidence",
                    "points in the voxel",
                    by_points,
                ),
                Panel {
                    title: "(55) free evidence before points at 3 m".into(),
                    x_label: "distance along the ray (m)".into(),
                    y_label: "free evidence".into(),
                    series: free
                        .into_iter()
                        .enumerate()
                        .map(|(k, (n, pts))| Series {
                            name: format!("{n} point{}", if n == 1 { "" } else { "s" }),
                            points: pts,
                            color: k,
                            ..Default::default()
                        })
                        .collect(),
                    y_range: Some((0.0, 1.05)),
                    ..Default::default()
                },
            ],
            2,
            2,
            (1200, 800),
        )
    }
}
