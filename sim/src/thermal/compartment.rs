//! Gas temperatures under the ceiling of a room with a fire: the room's hot layer by the
//! correlation of McCaffrey, Quintiere and Harkleroad (MQH), and Alpert's ceiling jet of the
//! fire's plume on top of it.
//!
//! - Hot layer: `dT_g = 6.85 (Q^2 / (A_o sqrt(H_o) h_k A_T))^(1/3)` K, with the heat release
//!   rate `Q` (kW), the opening's area `A_o` (m^2) and height `H_o` (m), the room's interior
//!   surface less the opening `A_T` (m^2) and the lining's effective heat transfer coefficient
//!   `h_k` (kW/m^2 K): B. J. McCaffrey, J. G. Quintiere and M. F. Harkleroad, "Estimating room
//!   temperatures and the likelihood of flashover using fire test data correlations", Fire
//!   Technology 17, 98-119 (1981). `h_k = sqrt(k rho c / t)` before the lining's thermal
//!   penetration time `t_p = (rho c / k) (delta / 2)^2`, `k / delta` after (the form of the
//!   NRC's fire dynamics tools, NUREG-1805 chapter 2). Fitted to layer rises up to about 600 K.
//!   The two forms differ by a factor of 2 at `t_p` (`sqrt(k rho c / t_p) = 2 k / delta`), so
//!   the layer's excess steps up by `2^(1/3)` there: the correlation's own discontinuity, kept.
//! - Ceiling jet: the maximum excess temperature of the steady jet under an unconfined ceiling,
//!   `16.9 Q^(2/3) / H^(5/3)` over the plume (`r / H <= 0.18`) and `5.38 (Q / r)^(2/3) / H`
//!   beyond, `H` the ceiling's height above the fire and `r` the distance from the plume's axis:
//!   R. L. Alpert, "Calculation of response time of ceiling-mounted fire detectors", Fire
//!   Technology 8, 181-195 (1972).
//! - The two are superposed: the jet's excess is added to the layer's temperature, as if the
//!   plume entrained ambient air all the way to the ceiling. This over-estimates the jet inside
//!   a deep layer (the plume then entrains hot gas and the jet's excess over it is smaller), so
//!   the sum is an upper estimate near the plume, the layer alone a lower one.

use super::ThermalProperties;

/// Alpert's maximum ceiling-jet excess temperature, K, of a fire of `q_kw` (total heat release
/// rate) under a ceiling `height_m` above it, at `r_m` from the plume's axis (seed figures
/// 85-87's room thermocouples; Alpert 1972).
///
/// ```
/// use sim::thermal::alpert_ceiling_jet_excess_k;
/// // Over the plume of a 35 kW fire under a 2.44 m ceiling: 16.9 35^(2/3) / 2.44^(5/3).
/// let over = alpert_ceiling_jet_excess_k(35.0, 2.44, 0.0);
/// assert!((over - 40.9).abs() < 0.1);
/// // Farther out the jet cools as r^(-2/3).
/// assert!(alpert_ceiling_jet_excess_k(35.0, 2.44, 2.0) < over);
/// ```
pub fn alpert_ceiling_jet_excess_k(q_kw: f64, height_m: f64, r_m: f64) -> f64 {
    if !(q_kw > 0.0 && height_m > 0.0) {
        return 0.0;
    }
    let r = r_m.abs();
    if r <= 0.18 * height_m {
        16.9 * q_kw.powf(2.0 / 3.0) / height_m.powf(5.0 / 3.0)
    } else {
        5.38 * (q_kw / r).powf(2.0 / 3.0) / height_m
    }
}

/// MQH's effective heat transfer coefficient of a lining `t_s` after ignition, kW/(m^2 K):
/// `sqrt(k rho c / t)` before the thermal penetration time `t_p = (rho c / k) (delta / 2)^2`,
/// `k / delta` after. Infinite at `t_s <= 0` (a cold lining takes all the heat at first).
pub fn mqh_lining_coefficient_kw_m2k(lining: &ThermalProperties, t_s: f64) -> f64 {
    let (k, rho, c, delta) = (
        lining.conductivity_w_mk,
        lining.density_kg_m3,
        lining.specific_heat_j_kgk,
        lining.thickness_m,
    );
    let t_p = rho * c / k * (0.5 * delta).powi(2);
    let h_w = if t_s <= 0.0 {
        f64::INFINITY
    } else if t_s < t_p {
        (k * rho * c / t_s).sqrt()
    } else {
        k / delta
    };
    h_w / 1000.0
}

/// A room with one opening, lined with one material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Room {
    /// Floor dimensions, m.
    pub floor_m: [f64; 2],
    /// Ceiling height above the floor, m.
    pub height_m: f64,
    /// The opening (a doorway): width and height, m.
    pub opening_m: [f64; 2],
    /// The lining of walls and ceiling.
    pub lining: ThermalProperties,
}

impl Room {
    /// The interior surface (floor, ceiling and walls) less the opening, `A_T`, m^2.
    pub fn lining_area_m2(&self) -> f64 {
        let [w, d] = self.floor_m;
        let h = self.height_m;
        2.0 * (w * d + w * h + d * h) - self.opening_m[0] * self.opening_m[1]
    }

    /// MQH's hot-layer excess temperature, K, `t_s` after ignition with the fire at `q_kw`.
    pub fn layer_excess_k(&self, q_kw: f64, t_s: f64) -> f64 {
        let h_k = mqh_lining_coefficient_kw_m2k(&self.lining, t_s);
        if !(q_kw > 0.0) || !h_k.is_finite() {
            return 0.0;
        }
        let [w_o, h_o] = self.opening_m;
        let ventilation = w_o * h_o * h_o.sqrt();
        6.85 * (q_kw * q_kw / (ventilation * h_k * self.lining_area_m2())).cbrt()
    }

    /// Gas temperature excess, K, at `r_m` from the plume's axis just under the ceiling,
    /// `t_s` after ignition, for a fire of `q_kw` whose base is `fire_base_m` above the floor:
    /// the layer's excess plus the jet's ([`alpert_ceiling_jet_excess_k`]).
    pub fn ceiling_excess_k(&self, q_kw: f64, t_s: f64, fire_base_m: f64, r_m: f64) -> f64 {
        self.layer_excess_k(q_kw, t_s) + alpert_ceiling_jet_excess_k(q_kw, self.height_m - fire_base_m, r_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::thermal::PRESETS;

    fn gypsum() -> ThermalProperties {
        PRESETS
            .iter()
            .find(|p| p.name == "gypsum-board-16mm")
            .map(|p| p.properties)
            .unwrap_or_else(|| panic!("gypsum preset"))
    }

    /// Property: Alpert's two regimes meet at r = 0.18 H (within 0.2%: 16.9 against
    /// 5.38 / 0.18^(2/3) = 16.87, the correlation's rounding) and the jet falls off as r^(-2/3)
    /// beyond.
    #[test]
    fn alpert_regimes_meet_and_decay() {
        for (q, h) in [(35.0, 2.44), (500.0, 4.0)] {
            let r = 0.18 * h;
            let inner = alpert_ceiling_jet_excess_k(q, h, r);
            let outer = alpert_ceiling_jet_excess_k(q, h, r * (1.0 + 1e-9));
            assert!((inner / outer - 1.0).abs() < 2e-3, "{inner} vs {outer}");
            let ratio =
                alpert_ceiling_jet_excess_k(q, h, 2.0 * r) / alpert_ceiling_jet_excess_k(q, h, 4.0 * r);
            assert!((ratio - 2f64.powf(2.0 / 3.0)).abs() < 1e-12);
        }
        assert_eq!(alpert_ceiling_jet_excess_k(0.0, 2.44, 0.0), 0.0);
    }

    /// Property: the layer's excess grows as Q^(2/3) and as the lining warms (h_k falls as
    /// t^(-1/2) until the penetration time, then holds at k / delta), and the penetration
    /// time of 16 mm gypsum is (rho c / k) (delta / 2)^2.
    #[test]
    fn mqh_layer_scales_as_the_correlation() {
        let room = Room {
            floor_m: [3.0, 3.0],
            height_m: 2.44,
            opening_m: [0.9, 2.0],
            lining: gypsum(),
        };
        assert!((room.lining_area_m2() - (2.0 * (9.0 + 3.0 * 2.44 * 2.0) - 1.8)).abs() < 1e-12);
        let l = room.lining;
        let t_p = l.density_kg_m3 * l.specific_heat_j_kgk / l.conductivity_w_mk * 0.008 * 0.008;
        let t = 0.5 * t_p;
        let ratio = room.layer_excess_k(80.0, t) / room.layer_excess_k(10.0, t);
        assert!((ratio - 8f64.powf(2.0 / 3.0)).abs() < 1e-12, "{ratio}");
        // h_k ~ t^(-1/2) before t_p: the excess ~ t^(1/6).
        let growth = room.layer_excess_k(35.0, t) / room.layer_excess_k(35.0, t / 4.0);
        assert!((growth - 4f64.powf(1.0 / 6.0)).abs() < 1e-12, "{growth}");
        // After t_p, steady.
        assert_eq!(
            room.layer_excess_k(35.0, 2.0 * t_p),
            room.layer_excess_k(35.0, 5.0 * t_p)
        );
        let h_after = mqh_lining_coefficient_kw_m2k(&l, 2.0 * t_p);
        assert!((h_after - l.conductivity_w_mk / l.thickness_m / 1000.0).abs() < 1e-15);
        assert_eq!(room.layer_excess_k(35.0, 0.0), 0.0);
        assert_eq!(room.layer_excess_k(0.0, t), 0.0);
        // By hand, once the lining is penetrated: h_k = 0.16 / 0.016 W/m^2 K, A_T = 45.48 m^2,
        // A_o sqrt(H_o) = 1.8 sqrt(2): 6.85 (35^2 / (2.5456 x 0.01 x 45.48))^(1/3) = 69.8 K.
        assert!((room.layer_excess_k(35.0, 2.0 * t_p) - 69.8).abs() < 0.05);
    }
}
