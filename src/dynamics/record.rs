//! The sampled record and the signals it keeps. A long run can keep only the signals it
//! needs (`Outputs`): the record then holds those columns and nothing else, so its size is
//! known, and checked against the memory limit (`batch::check_memory`), before anything is
//! allocated.

use super::intervals::Intervals;
use super::model::{MeshState, State};
use crate::error::{GearError, Result};
use crate::ode::Stats;

/// Number of mesh quantities a record can keep: force, friction force, stiffness, deflection.
pub const MESH_QUANTITIES: usize = 4;

/// The signals a record keeps at every sample besides the time: state columns (the 8
/// coordinates, then their rates), acceleration columns (second derivatives of the 8
/// coordinates) and mesh quantities (force, friction force, stiffness, deflection), each a
/// bit mask over its columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Outputs {
    states: u16,
    accelerations: u8,
    mesh: u8,
}

impl Default for Outputs {
    fn default() -> Self {
        Outputs::ALL
    }
}

impl Outputs {
    /// Every signal (what a record held before signals could be left out).
    pub const ALL: Outputs = Outputs { states: u16::MAX, accelerations: u8::MAX, mesh: (1 << MESH_QUANTITIES) - 1 };

    /// The given state (0-15), acceleration (0-7) and mesh (0-3) columns.
    pub fn select(states: &[usize], accelerations: &[usize], mesh: &[usize]) -> Result<Self> {
        fn mask(name: &'static str, columns: &[usize], n: usize) -> Result<u32> {
            columns.iter().try_fold(0u32, |m, &c| {
                if c < n {
                    Ok(m | 1 << c)
                } else {
                    Err(GearError::parameter(name, c as f64, format!("a column index in 0..{n}")))
                }
            })
        }
        Ok(Outputs {
            states: mask("outputs (state column)", states, 16)? as u16,
            accelerations: mask("outputs (acceleration column)", accelerations, 8)? as u8,
            mesh: mask("outputs (mesh quantity)", mesh, MESH_QUANTITIES)? as u8,
        })
    }

    /// Values kept per sample besides the time.
    pub fn columns(&self) -> usize {
        self.state_columns() + self.acceleration_columns() + self.mesh.count_ones() as usize
    }

    pub fn state_columns(&self) -> usize {
        self.states.count_ones() as usize
    }

    pub fn acceleration_columns(&self) -> usize {
        self.accelerations.count_ones() as usize
    }

    /// Whether mesh quantity `i` (force, friction force, stiffness, deflection) is kept.
    pub fn keeps_mesh(&self, i: usize) -> bool {
        self.mesh >> i & 1 == 1
    }

    /// Values per sample of the widest signal kept: a matrix's columns, or 1.
    pub fn widest(&self) -> usize {
        self.state_columns().max(self.acceleration_columns()).max(usize::from(self.mesh != 0))
    }

    /// Bytes of a record of `samples` samples (the time included), as a float so that no
    /// count can overflow it.
    pub fn record_bytes(&self, samples: f64) -> f64 {
        samples * 8.0 * (1 + self.columns()) as f64
    }

    /// Whether a sample needs the right-hand side (accelerations or mesh quantities).
    fn needs_rhs(&self) -> bool {
        self.accelerations != 0 || self.mesh != 0
    }
}

/// The sampled record.
#[derive(Debug, Clone, Default)]
pub struct Record {
    pub t: Vec<f64>,
    /// Row-major (count, kept state columns), the kept columns in state order.
    pub states: Vec<f64>,
    /// Row-major (count, kept acceleration columns): second derivatives of the coordinates.
    pub accelerations: Vec<f64>,
    /// The mesh quantities, each empty when not kept.
    pub mesh_force: Vec<f64>,
    pub friction_force: Vec<f64>,
    pub mesh_stiffness: Vec<f64>,
    pub mesh_deflection: Vec<f64>,
    /// What the record keeps.
    pub outputs: Outputs,
    pub stats: Stats,
    /// Whether the teeth separated (or touched on the back side) at some point.
    pub contact_lost: bool,
    pub back_contact: bool,
    pub segments: u64,
    pub events: u64,
    /// Per-pair path only: when each strip stood open or on its back flank, from the first
    /// sample on (empty on the aggregate path).
    pub intervals: Intervals,
}

/// A buffer for `n` values, or a Memory error when the size overflows or the allocator
/// refuses (a failed allocation would otherwise abort the process, and the Python
/// interpreter with it).
fn buffer(n: Option<usize>, what: &str) -> Result<Vec<f64>> {
    let mut v = Vec::new();
    let n = n.ok_or_else(|| GearError::Memory(format!("the simulation record's {what} would need more than 2^64 bytes")))?;
    v.try_reserve_exact(n)
        .map_err(|e| GearError::Memory(format!("cannot allocate the simulation record's {what} ({n} values): {e}")))?;
    Ok(v)
}

impl Record {
    /// An empty record with room for `samples` samples of `outputs`, allocated up front.
    pub fn with_capacity(samples: usize, outputs: Outputs) -> Result<Self> {
        let mesh = |i: usize| if outputs.keeps_mesh(i) { Some(samples) } else { Some(0) };
        Ok(Record {
            t: buffer(Some(samples), "times")?,
            states: buffer(samples.checked_mul(outputs.state_columns()), "states")?,
            accelerations: buffer(samples.checked_mul(outputs.acceleration_columns()), "accelerations")?,
            mesh_force: buffer(mesh(0), "mesh force")?,
            friction_force: buffer(mesh(1), "friction force")?,
            mesh_stiffness: buffer(mesh(2), "mesh stiffness")?,
            mesh_deflection: buffer(mesh(3), "mesh deflection")?,
            outputs,
            ..Default::default()
        })
    }

    /// Appends the sample at `t` with state `z`; `rhs` gives the state's derivative and the
    /// mesh state there, and is called only when the record keeps one of them.
    #[inline]
    pub(crate) fn push(&mut self, t: f64, z: &State, rhs: impl FnOnce() -> (State, MeshState)) {
        let o = self.outputs;
        self.t.push(t);
        if o.states == u16::MAX {
            self.states.extend(z.iter());
        } else {
            self.states.extend((0..16).filter(|i| o.states >> i & 1 == 1).map(|i| z[i]));
        }
        if !o.needs_rhs() {
            return;
        }
        let (dz, m) = rhs();
        if o.accelerations == u8::MAX {
            self.accelerations.extend(dz.iter().skip(8));
        } else {
            self.accelerations.extend((0..8).filter(|i| o.accelerations >> i & 1 == 1).map(|i| dz[8 + i]));
        }
        for (i, (buf, value)) in [
            (&mut self.mesh_force, m.force),
            (&mut self.friction_force, m.friction),
            (&mut self.mesh_stiffness, m.stiffness),
            (&mut self.mesh_deflection, m.deflection),
        ]
        .into_iter()
        .enumerate()
        {
            if o.keeps_mesh(i) {
                buf.push(value);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selection_counts_columns_and_refuses_bad_indices() {
        let o = Outputs::select(&[5, 13], &[5], &[0, 3]).unwrap();
        assert_eq!((o.state_columns(), o.acceleration_columns(), o.columns(), o.widest()), (2, 1, 5, 2));
        assert!(o.keeps_mesh(3) && !o.keeps_mesh(1));
        assert_eq!(Outputs::ALL.columns(), 28);
        assert_eq!(Outputs::ALL.record_bytes(10.0), 10.0 * 8.0 * 29.0);
        assert!(matches!(Outputs::select(&[16], &[], &[]), Err(GearError::Parameter { .. })));
        assert!(matches!(Outputs::select(&[], &[8], &[]), Err(GearError::Parameter { .. })));
        assert!(matches!(Outputs::select(&[], &[], &[4]), Err(GearError::Parameter { .. })));
    }

    #[test]
    fn push_keeps_the_selected_columns_only() {
        let o = Outputs::select(&[1, 9], &[2], &[1]).unwrap();
        let mut r = Record::with_capacity(2, o).unwrap();
        let z = State::from_iterator((0..16).map(|i| i as f64));
        let dz = State::from_iterator((0..16).map(|i| 100.0 + i as f64));
        let m = MeshState { force: 1.0, friction: 2.0, stiffness: 3.0, deflection: 4.0, ..Default::default() };
        r.push(0.5, &z, || (dz, m));
        assert_eq!((r.t.as_slice(), r.states.as_slice(), r.accelerations.as_slice()), (&[0.5][..], &[1.0, 9.0][..], &[110.0][..]));
        assert_eq!((r.friction_force.as_slice(), r.mesh_force.len(), r.mesh_stiffness.len()), (&[2.0][..], 0, 0));
        let mut states_only = Record::with_capacity(1, Outputs::select(&[0], &[], &[]).unwrap()).unwrap();
        states_only.push(0.0, &z, || unreachable!("states only: no right-hand side"));
        assert_eq!(states_only.states, vec![0.0]);
    }

    #[test]
    fn an_impossible_record_is_a_memory_error_not_an_abort() {
        assert!(matches!(Record::with_capacity(usize::MAX / 2, Outputs::ALL), Err(GearError::Memory(_))));
        assert!(matches!(Record::with_capacity(1 << 60, Outputs::select(&[0], &[], &[]).unwrap()), Err(GearError::Memory(_))));
    }
}
