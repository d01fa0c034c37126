//! Several smoke fields superposed in one scene (a layer plus a voxel grid, say), with the
//! same particulate optics: their mass concentrations add; the gas temperature is the hottest
//! field's (ambient plus the largest excess over ambient).

use super::{AxisBox, MediumSegment, SmokeField, SmokeState, Turbulence, TurbulenceAt};
use glam::DVec3;

/// Fields superposed, each with its own turbulent structure (or none).
#[derive(Debug)]
pub struct SuperposedField {
    fields: Vec<(Box<dyn SmokeField>, Option<Turbulence>)>,
    ambient_k: f64,
}

impl SuperposedField {
    /// The superposition of `fields` in air at `ambient_k`.
    pub fn new(fields: Vec<(Box<dyn SmokeField>, Option<Turbulence>)>, ambient_k: f64) -> Self {
        Self { fields, ambient_k }
    }
}

struct SuperposedState<'a> {
    states: Vec<Box<dyn SmokeState + 'a>>,
    ambient_k: f64,
}

impl SmokeField for SuperposedField {
    fn at_with<'a>(&'a self, t: f64, _: Option<TurbulenceAt<'a>>) -> Box<dyn SmokeState + 'a> {
        Box::new(SuperposedState {
            states: self
                .fields
                .iter()
                .map(|(f, s)| f.at_with(t, s.as_ref().map(|s| s.at(t))))
                .collect(),
            ambient_k: self.ambient_k,
        })
    }

    fn bounds(&self) -> Option<AxisBox> {
        // The structures live inside each field; the superposition carries none of its own.
        None
    }

    fn set_seed(&mut self, seed: u64) {
        for (k, (_, s)) in self.fields.iter_mut().enumerate() {
            if let Some(s) = s {
                // A stream per field, so the fields' structures are independent.
                s.set_seed(crate::rng::stream_seed(seed, k as u64, "superposed smoke"));
            }
        }
    }
}

impl SuperposedState<'_> {
    fn hottest(&self, temperatures: impl Iterator<Item = f64>) -> f64 {
        self.ambient_k + temperatures.map(|t| t - self.ambient_k).fold(0.0, f64::max)
    }
}

impl SmokeState for SuperposedState<'_> {
    fn mass_concentration(&self, point: DVec3) -> f64 {
        self.states.iter().map(|s| s.mass_concentration(point)).sum()
    }

    fn gas_temperature(&self, point: DVec3) -> f64 {
        self.hottest(self.states.iter().map(|s| s.gas_temperature(point)))
    }

    fn mass_path(&self, from: DVec3, to: DVec3) -> f64 {
        self.states.iter().map(|s| s.mass_path(from, to)).sum()
    }

    fn for_each_segment(&self, from: DVec3, to: DVec3, visit: &mut dyn FnMut(MediumSegment)) {
        // Every field's pieces, then the pieces between consecutive boundaries of any field,
        // each with the sum of the concentrations covering it. The buffers are the thread's,
        // reused from ray to ray (taken out, so a nested call just makes its own).
        let (mut pieces, mut cuts) = SCRATCH.with(|s| s.take());
        pieces.clear();
        cuts.clear();
        for s in &self.states {
            s.for_each_segment(from, to, &mut |seg| pieces.push(seg));
        }
        cuts.extend(pieces.iter().flat_map(|p| [p.s_start, p.s_end]));
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        for w in cuts.windows(2) {
            let (a, b) = (w[0], w[1]);
            if b <= a {
                continue;
            }
            let (mut mass, mut covering, mut constant, mut excess) = (0.0, 0usize, true, 0.0_f64);
            for p in pieces.iter().filter(|p| p.s_start <= a && p.s_end >= b) {
                covering += 1;
                mass += p.mass_concentration;
                match p.temperature_k {
                    Some(t) => excess = excess.max(t - self.ambient_k),
                    None => constant = false,
                }
            }
            if covering == 0 {
                continue;
            }
            // A field without smoke here may still hold hotter gas: the temperature is
            // constant over the piece only when every field's piece covers it with one.
            visit(MediumSegment {
                s_start: a,
                s_end: b,
                mass_concentration: mass,
                temperature_k: (constant && covering == self.states.len()).then_some(self.ambient_k + excess),
            });
        }
        SCRATCH.with(|s| s.set((pieces, cuts)));
    }
}

thread_local! {
    static SCRATCH: std::cell::Cell<(Vec<MediumSegment>, Vec<f64>)> = const { std::cell::Cell::new((Vec::new(), Vec::new())) };
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Timeline;
    use crate::smoke::UniformLayer;
    use crate::smoke::field::numeric_mass_path;

    fn layer(lo: [f64; 3], hi: [f64; 3], g_m3: f64, t_k: f64) -> Box<dyn SmokeField> {
        Box::new(UniformLayer {
            region: AxisBox::new(DVec3::from(lo), DVec3::from(hi)),
            concentration: Timeline::constant(g_m3),
            temperature: Timeline::constant(t_k),
            ambient_k: 293.15,
        })
    }

    /// Property: two overlapping layers add their concentrations at points and along paths
    /// (exactly, against midpoint integration), their pieces tile the overlap with the summed
    /// concentration, and the gas temperature is the hotter one's.
    #[test]
    fn overlapping_layers_add() {
        let f = SuperposedField::new(
            vec![
                (layer([0.0, -1.0, 1.0], [4.0, 1.0, 2.0], 0.1, 330.0), None),
                (layer([2.0, -1.0, 0.0], [6.0, 1.0, 1.5], 0.05, 360.0), None),
            ],
            293.15,
        );
        let s = f.at(0.0);
        assert!((s.mass_concentration(DVec3::new(3.0, 0.0, 1.2)) - 0.15).abs() < 1e-12);
        assert!((s.mass_concentration(DVec3::new(1.0, 0.0, 1.2)) - 0.1).abs() < 1e-12);
        assert!((s.gas_temperature(DVec3::new(3.0, 0.0, 1.2)) - 360.0).abs() < 1e-9);
        let (a, b) = (DVec3::new(-1.0, 0.0, 1.2), DVec3::new(7.0, 0.2, 1.3));
        let exact = s.mass_path(a, b);
        assert!(
            (exact - numeric_mass_path(s.as_ref(), a, b, 200_000)).abs() < 1e-5,
            "{exact}"
        );
        let mut sum = 0.0;
        let mut last = 0.0;
        s.for_each_segment(a, b, &mut |seg| {
            assert!(seg.s_start >= last - 1e-12);
            last = seg.s_end;
            sum += seg.mass_concentration * (seg.s_end - seg.s_start);
        });
        assert!((sum - exact).abs() < 1e-12, "{sum} vs {exact}");
    }
}
