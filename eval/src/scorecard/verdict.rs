//! A claim's verdict, computed from its checks.

use super::evidence::Check;

/// How a seed claim fares in this reproduction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Verdict {
    /// Every check of the claim holds.
    Reproduced,
    /// Some checks hold, some do not.
    Partly,
    /// No check holds.
    NotReproduced,
    /// The outcome follows from an input taken from the seed, so it is no evidence either way.
    ByConstruction,
    /// A metric the claim needs is not in the results (an experiment not run, or no value).
    NotTestable,
}

impl Verdict {
    /// Every verdict, in the order the report counts them.
    pub const ALL: [Verdict; 5] = [
        Verdict::Reproduced,
        Verdict::Partly,
        Verdict::NotReproduced,
        Verdict::ByConstruction,
        Verdict::NotTestable,
    ];

    /// The name in `scorecard.csv`.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::Partly => "partly",
            Verdict::NotReproduced => "not reproduced",
            Verdict::ByConstruction => "by construction",
            Verdict::NotTestable => "not testable",
        }
    }

    /// The rule, as written in every claim's note.
    pub const RULE: &'static str = "reproduced when every check holds, not reproduced when none does, partly \
         otherwise; by construction when the claim's outcome follows from an input taken from the seed (the \
         checks are still shown); not testable when a metric a check needs is absent (a threshold that was never crossed is \
         not absent: a check that it was crossed near some visibility fails)";
}

/// The verdict of a claim from its checks; `by_construction` when its outcome follows from a
/// seed input.
///
/// ```
/// use eval::scorecard::{judge, Check, Verdict};
/// let yes = Check::new("a", "a 1", Some(true));
/// let no = Check::new("b", "b 2", Some(false));
/// assert_eq!(judge(&[yes.clone(), yes.clone()], false), Verdict::Reproduced);
/// assert_eq!(judge(&[yes.clone(), no.clone()], false), Verdict::Partly);
/// assert_eq!(judge(&[no.clone()], false), Verdict::NotReproduced);
/// assert_eq!(judge(&[no.clone()], true), Verdict::ByConstruction);
/// assert_eq!(judge(&[yes, Check::new("c", "c n/a", None)], true), Verdict::NotTestable);
/// ```
pub fn judge(checks: &[Check], by_construction: bool) -> Verdict {
    if checks.is_empty() || checks.iter().any(|c| c.holds.is_none()) {
        return Verdict::NotTestable;
    }
    if by_construction {
        return Verdict::ByConstruction;
    }
    let holding = checks.iter().filter(|c| c.holds == Some(true)).count();
    if holding == checks.len() {
        Verdict::Reproduced
    } else if holding == 0 {
        Verdict::NotReproduced
    } else {
        Verdict::Partly
    }
}

/// What the checks alone give, ignoring `by construction` (shown in the note of a claim that is).
pub fn checks_alone(checks: &[Check]) -> Verdict {
    judge(checks, false)
}
