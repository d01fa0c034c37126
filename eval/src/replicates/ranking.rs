//! Rankings over seed replicates: the items of a group (the fusion variants, the hallway's
//! sensors, the ch3 filters of one scene) ordered by their mean over the seeds, with an order
//! claimed between two items only where the seeds separate them: the 95% interval of their
//! paired per-seed difference excludes zero.

use super::interval::{ReplicateStats, paired_stats, replicate_stats};
use crate::experiments::ch4::{HALLWAY_SENSORS, PHASES, REGIONS, STATES};
use crate::summary::{format_number, format_short};
use pipeline::fusion::Variant;

/// Which end of a metric is better.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Better {
    /// Higher values are better (accuracy, accurate minus inaccurate).
    Higher,
    /// Lower values are better (inaccuracy).
    Lower,
}

impl Better {
    /// The name in `rankings.csv`.
    pub fn name(self) -> &'static str {
        match self {
            Better::Higher => "higher",
            Better::Lower => "lower",
        }
    }
}

/// A group of comparable metrics: one per item, all of one quantity.
#[derive(Clone, Debug, PartialEq)]
pub struct RankGroup {
    /// The group, e.g. `occupied.overall.accuracy.all` or `object.isothermal`.
    pub name: String,
    /// Which end is better.
    pub better: Better,
    /// `(item, metric)`: each item's metric in the experiment's summary.
    pub items: Vec<(String, String)>,
}

/// The ranking groups of experiment `id` among the `metrics` its summary has: the fusion
/// variants per state, measure and phase (`fusion-variants`), the LIDAR, LWIR and fused maps per
/// state, region, measure and phase (`ch4-hallway`), the filters per test and scene by their best
/// setting's accurate minus inaccurate (`ch3-filters-object`, `ch3-filters-boundary`). Other
/// experiments have none.
///
/// ```
/// let metrics = ["object.isothermal.none.accurate_minus_inaccurate_pct",
///     "object.isothermal.StereoWienFC.accurate_minus_inaccurate_pct", "object.isothermal.top_filter"];
/// let groups = eval::replicates::ranking_groups("ch3-filters-object", &metrics);
/// assert_eq!(groups.len(), 1);
/// assert_eq!(groups[0].name, "object.isothermal");
/// assert_eq!(groups[0].items[1].0, "StereoWienFC");
/// ```
pub fn ranking_groups(id: &str, metrics: &[&str]) -> Vec<RankGroup> {
    let has = |m: &str| metrics.contains(&m);
    let measures = [("accuracy", Better::Higher), ("inaccuracy", Better::Lower)];
    let mut groups = Vec::new();
    let mut push = |name: String, better: Better, items: Vec<(String, String)>| {
        let items: Vec<(String, String)> = items.into_iter().filter(|(_, m)| has(m)).collect();
        if items.len() >= 2 {
            groups.push(RankGroup { name, better, items });
        }
    };
    match id {
        "fusion-variants" => {
            for state in STATES {
                for (measure, better) in measures {
                    for phase in PHASES {
                        let items = Variant::ALL
                            .iter()
                            .map(|v| {
                                (
                                    v.name().to_string(),
                                    format!("{}.{}.overall.{measure}.{phase}", v.name(), state.name()),
                                )
                            })
                            .collect();
                        push(
                            format!("{}.overall.{measure}.{phase}", state.name()),
                            better,
                            items,
                        );
                    }
                }
            }
        }
        "ch4-hallway" => {
            for state in STATES {
                for region in REGIONS {
                    for (measure, better) in measures {
                        for phase in PHASES {
                            let items = HALLWAY_SENSORS
                                .iter()
                                .map(|(sensor, _)| {
                                    (
                                        sensor.to_string(),
                                        format!("{}.{region}.{sensor}.{measure}.{phase}", state.name()),
                                    )
                                })
                                .collect();
                            push(
                                format!("{}.{region}.{measure}.{phase}", state.name()),
                                better,
                                items,
                            );
                        }
                    }
                }
            }
        }
        "ch3-filters-object" | "ch3-filters-boundary" => {
            const SCORE: &str = ".accurate_minus_inaccurate_pct";
            let mut by_scene: Vec<(String, Vec<(String, String)>)> = Vec::new();
            for m in metrics {
                let Some(prefix) = m.strip_suffix(SCORE) else {
                    continue;
                };
                let Some((scene, filter)) = prefix.rsplit_once('.') else {
                    continue;
                };
                let item = (filter.to_string(), m.to_string());
                match by_scene.iter_mut().find(|(s, _)| s == scene) {
                    Some((_, items)) => items.push(item),
                    None => by_scene.push((scene.to_string(), vec![item])),
                }
            }
            for (scene, items) in by_scene {
                push(scene, Better::Higher, items);
            }
        }
        _ => {}
    }
    groups
}

/// One item of a ranking.
#[derive(Clone, Debug, PartialEq)]
pub struct RankedItem {
    /// The item (a variant, sensor or filter).
    pub item: String,
    /// Its metric over the seeds.
    pub stats: ReplicateStats,
    /// The items it is better than with the seeds separating them.
    pub better_than: Vec<String>,
    /// The items the seeds do not separate it from (their paired difference's interval holds
    /// zero).
    pub not_separated_from: Vec<String>,
}

/// A group's items, best mean first.
#[derive(Clone, Debug, PartialEq)]
pub struct Ranking {
    /// The group.
    pub group: String,
    /// Which end is better.
    pub better: Better,
    /// The items, best mean first.
    pub items: Vec<RankedItem>,
}

/// Whether the seeds separate `a` from `b`: `Some(true)` when `a` is better (the 95% interval of
/// the paired difference lies wholly on `a`'s side), `Some(false)` when `b` is, `None` when the
/// interval holds zero (or fewer than two seeds give both).
///
/// ```
/// use eval::replicates::{Better, separated};
/// let a = [Some(0.80), Some(0.82), Some(0.81)];
/// let b = [Some(0.70), Some(0.73), Some(0.71)];
/// let c = [Some(0.85), Some(0.74), Some(0.83)];
/// assert_eq!(separated(&a, &b, Better::Higher), Some(true));
/// assert_eq!(separated(&a, &b, Better::Lower), Some(false));
/// assert_eq!(separated(&a, &c, Better::Higher), None);
/// ```
pub fn separated(a: &[Option<f64>], b: &[Option<f64>], better: Better) -> Option<bool> {
    let d = paired_stats(a, b, |x, y| x - y)?;
    if d.n < 2 {
        return None;
    }
    let (low, high) = d.interval_95();
    let a_higher = if low > 0.0 {
        true
    } else if high < 0.0 {
        false
    } else {
        return None;
    };
    Some(a_higher == (better == Better::Higher))
}

/// Ranks `group` by the per-seed values `values(metric)` gives (`None`: the metric is not in
/// the replicates; such items are left out).
pub fn rank<'a>(group: &RankGroup, values: impl Fn(&str) -> Option<&'a [Option<f64>]>) -> Ranking {
    let present: Vec<(&str, &[Option<f64>], ReplicateStats)> = group
        .items
        .iter()
        .filter_map(|(item, metric)| {
            let v = values(metric)?;
            Some((item.as_str(), v, replicate_stats(v)?))
        })
        .collect();
    let mut items: Vec<RankedItem> = present
        .iter()
        .map(|(item, v, stats)| {
            let mut better_than = Vec::new();
            let mut not_separated_from = Vec::new();
            for (other, w, _) in &present {
                if other == item {
                    continue;
                }
                match separated(v, w, group.better) {
                    Some(true) => better_than.push(other.to_string()),
                    Some(false) => {}
                    None => not_separated_from.push(other.to_string()),
                }
            }
            RankedItem {
                item: item.to_string(),
                stats: *stats,
                better_than,
                not_separated_from,
            }
        })
        .collect();
    items.sort_by(|a, b| match group.better {
        Better::Higher => b.stats.mean.total_cmp(&a.stats.mean),
        Better::Lower => a.stats.mean.total_cmp(&b.stats.mean),
    });
    Ranking {
        group: group.name.clone(),
        better: group.better,
        items,
    }
}

impl Ranking {
    /// The ranking as one line: items best first, `>` where the seeds separate an item from the
    /// next, `~` where they do not, each with its mean and 95% interval.
    ///
    /// ```
    /// use eval::replicates::{Better, RankGroup, rank};
    /// let group = RankGroup {
    ///     name: "g".into(),
    ///     better: Better::Higher,
    ///     items: vec![("a".into(), "m_a".into()), ("b".into(), "m_b".into()), ("c".into(), "m_c".into())],
    /// };
    /// let a = [Some(0.80), Some(0.82), Some(0.81)];
    /// let b = [Some(0.70), Some(0.73), Some(0.71)];
    /// let c = [Some(0.74), Some(0.69), Some(0.70)];
    /// let r = rank(&group, |m| match m { "m_a" => Some(&a[..]), "m_b" => Some(&b[..]), _ => Some(&c[..]) });
    /// assert!(r.line().starts_with("a 0.81 [0.785, 0.835] > b"), "{}", r.line());
    /// assert!(r.line().contains(" ~ c"), "{}", r.line());
    /// ```
    pub fn line(&self) -> String {
        let mut s = String::new();
        for (k, it) in self.items.iter().enumerate() {
            if k > 0 {
                let prev = &self.items[k - 1];
                s.push_str(if prev.better_than.contains(&it.item) {
                    " > "
                } else {
                    " ~ "
                });
            }
            let (low, high) = it.stats.interval_95();
            s.push_str(&format!(
                "{} {} [{}, {}]",
                it.item,
                format_short(it.stats.mean),
                format_short(low),
                format_short(high)
            ));
        }
        s
    }

    /// The rows of `rankings.csv` for this group.
    pub fn rows(&self) -> Vec<Vec<String>> {
        self.items
            .iter()
            .enumerate()
            .map(|(k, it)| {
                let (low, high) = it.stats.interval_95();
                vec![
                    self.group.clone(),
                    self.better.name().to_string(),
                    (k + 1).to_string(),
                    it.item.clone(),
                    it.stats.n.to_string(),
                    format_number(it.stats.mean),
                    format_number(it.stats.sd),
                    format_number(low),
                    format_number(high),
                    it.better_than.join(" "),
                    it.not_separated_from.join(" "),
                ]
            })
            .collect()
    }
}

/// The header of `rankings.csv`.
pub const RANKINGS_HEADER: [&str; 11] = [
    "group",
    "better",
    "rank",
    "item",
    "seeds",
    "mean",
    "sd",
    "ci95_low",
    "ci95_high",
    "better_than",
    "not_separated_from",
];

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: an order is claimed only where the paired interval excludes zero: two items
    /// whose seeds swap order are not separated however far their means lie apart, and an item
    /// shifted by the same amount in every seed is separated however noisy the seeds are.
    #[test]
    fn order_only_where_seeds_separate() {
        let noisy = [Some(0.1), Some(0.9), Some(0.5), Some(0.3)];
        let shifted: Vec<Option<f64>> = noisy.iter().map(|v| v.map(|x| x + 0.01)).collect();
        assert_eq!(separated(&shifted, &noisy, Better::Higher), Some(true));
        let swapping = [Some(0.9), Some(0.1), Some(0.95), Some(0.2)];
        let other = [Some(0.1), Some(0.8), Some(0.15), Some(0.7)];
        assert_eq!(separated(&swapping, &other, Better::Higher), None);
        // One seed bounds nothing.
        assert_eq!(separated(&[Some(2.0)], &[Some(1.0)], Better::Higher), None);
    }

    /// Property: a lower-is-better group ranks the smallest mean first, and `better_than` and
    /// `not_separated_from` partition the other items.
    #[test]
    fn lower_is_better_and_partition() {
        let group = RankGroup {
            name: "occupied.overall.inaccuracy.all".into(),
            better: Better::Lower,
            items: vec![
                ("ds".into(), "ds".into()),
                ("lidar-only".into(), "lidar".into()),
                ("bayes".into(), "bayes".into()),
            ],
        };
        let ds = [Some(0.36), Some(0.37), Some(0.35)];
        let lidar = [Some(0.02), Some(0.021), Some(0.019)];
        let bayes = [Some(0.30), Some(0.45), Some(0.36)];
        let r = rank(&group, |m| match m {
            "ds" => Some(&ds[..]),
            "lidar" => Some(&lidar[..]),
            "bayes" => Some(&bayes[..]),
            _ => None,
        });
        let order: Vec<&str> = r.items.iter().map(|i| i.item.as_str()).collect();
        assert_eq!(order, ["lidar-only", "ds", "bayes"]);
        assert_eq!(r.items[0].better_than, ["ds", "bayes"]);
        for it in &r.items {
            assert_eq!(
                it.better_than.len()
                    + it.not_separated_from.len()
                    + r.items
                        .iter()
                        .filter(|o| o.better_than.contains(&it.item))
                        .count(),
                2
            );
        }
        assert!(r.items[1].not_separated_from.contains(&"bayes".to_string()));
    }

    /// Property: the groups of the ranked experiments name metrics the experiments write; an
    /// experiment without rankings has none.
    #[test]
    fn groups_of_each_experiment() {
        let m = [
            "ds.occupied.overall.accuracy.all",
            "bayes.occupied.overall.accuracy.all",
            "lidar-only.occupied.overall.accuracy.all",
        ];
        let g = ranking_groups("fusion-variants", &m);
        assert_eq!(g.len(), 1);
        assert_eq!(g[0].name, "occupied.overall.accuracy.all");
        assert_eq!(g[0].items.len(), 3);
        let h = [
            "occupied.upper.lidar.inaccuracy.dense",
            "occupied.upper.fused.inaccuracy.dense",
            "occupied.upper.lwir.inaccuracy.dense_min",
        ];
        let g = ranking_groups("ch4-hallway", &h);
        assert_eq!(g.len(), 1);
        assert_eq!(
            (g[0].name.as_str(), g[0].better),
            ("occupied.upper.inaccuracy.dense", Better::Lower)
        );
        assert!(ranking_groups("appA-smoke", &m).is_empty());
    }
}
