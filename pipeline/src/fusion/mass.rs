//! Basic probability assignments over the frame {Occ, F} (seed eq. 9-12).

/// The masses of one voxel: `m(Occ)`, `m(F)`, and by eq. 12 the ignorance
/// `m({Occ, F}) = 1 - m(Occ) - m(F)`; `m(empty) = 0` always (eq. 11).
///
/// ```
/// use pipeline::fusion::Mass;
/// let m = Mass::new(0.3, 0.5).unwrap();
/// assert!((m.ignorance() - 0.2).abs() < 1e-6);
/// assert_eq!(Mass::VACUOUS.ignorance(), 1.0);
/// assert!(Mass::new(0.7, 0.5).is_none());
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Mass {
    /// Evidence for occupied, `m(Occ)`.
    pub occupied: f32,
    /// Evidence for free space, `m(F)`.
    pub free: f32,
}

impl Mass {
    /// Total ignorance: `m({Occ, F}) = 1`.
    pub const VACUOUS: Mass = Mass {
        occupied: 0.0,
        free: 0.0,
    };

    /// A mass, if `occupied` and `free` are in [0, 1] and sum to at most 1.
    pub fn new(occupied: f32, free: f32) -> Option<Self> {
        let ok =
            (0.0..=1.0).contains(&occupied) && (0.0..=1.0).contains(&free) && occupied + free <= 1.0 + 1e-6;
        ok.then_some(Self { occupied, free })
    }

    /// `m({Occ, F})`, eq. 12.
    #[inline]
    pub fn ignorance(&self) -> f32 {
        (1.0 - self.occupied - self.free).max(0.0)
    }
}

/// The thresholded state of a voxel (figure 48b), also used for ground truth.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VoxelState {
    /// Occupied.
    Occupied,
    /// Free space.
    Free,
    /// Neither indicated.
    Unknown,
}

impl VoxelState {
    /// The name written in CSV files: `occupied`, `free`, `unknown`.
    pub fn name(self) -> &'static str {
        match self {
            VoxelState::Occupied => "occupied",
            VoxelState::Free => "free",
            VoxelState::Unknown => "unknown",
        }
    }
}

/// Thresholds from masses to states: a voxel is occupied when `m(Occ) >= occupied` and
/// `m(Occ) > m(F)`, free when `m(F) >= free` and `m(F) > m(Occ)`, unknown otherwise. The seed
/// gives no values; the defaults (0.1) sit well below the largest halved single-sensor mass
/// (0.495), so one confident sensor is enough.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thresholds {
    /// Least `m(Occ)` for occupied.
    pub occupied: f32,
    /// Least `m(F)` for free.
    pub free: f32,
}

impl Default for Thresholds {
    fn default() -> Self {
        Self {
            occupied: 0.1,
            free: 0.1,
        }
    }
}

impl Thresholds {
    /// The state of a mass.
    #[inline]
    pub fn state(&self, m: Mass) -> VoxelState {
        if m.occupied >= self.occupied && m.occupied > m.free {
            VoxelState::Occupied
        } else if m.free >= self.free && m.free > m.occupied {
            VoxelState::Free
        } else {
            VoxelState::Unknown
        }
    }
}
