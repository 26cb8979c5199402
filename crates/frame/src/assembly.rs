//! The planar frame of the paper's Section 2 (Fig. 1): one equivalent column
//! line carrying concentrated floor masses, with rotational springs `k_beta`
//! partially restraining each level's rotation.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::FrameError;
use crate::element;

/// Section and material of the equivalent column (the four columns together,
/// or one column scaled, as the caller decides).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ColumnSection {
    /// Young's modulus, Pa.
    pub e_pa: f64,
    /// Second moment of area about the bending axis, m^4.
    pub i_m4: f64,
    /// Cross-section area, m^2.
    pub a_m2: f64,
    /// Mass per unit length, kg/m.
    pub mass_per_length_kg_m: f64,
}

/// How the rotational springs `k_beta` of Section 2 act on a level.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum LevelRestraint {
    /// A spring from the level's (continuous) column rotation to the ground,
    /// N m/rad, at every level above the base.
    /// Rotational spring to the ground at every level above the base.
    Grounded {
        /// The spring, N m/rad.
        k_nm_per_rad: f64,
    },
    /// Rigid floors that do not rotate; every column end is joined to its
    /// floor (and to the base plate) through a spring, N m/rad.
    /// Rotational spring between each column end and its floor.
    SemiRigidJoints {
        /// The spring, N m/rad.
        k_nm_per_rad: f64,
    },
}

/// Column mass model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ColumnMass {
    /// Cubic Hermite (bending) and linear (axial) shape functions.
    Consistent,
    /// Half of each element's mass at each end, no rotary inertia.
    Lumped,
}

/// How the base plate is held.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum BaseCondition {
    /// Base locked, as in the modal tests of Section 3.2.
    Fixed,
    /// Base plate free to translate horizontally (on the roller bearings of
    /// Section 4), carrying the base mass; its rotation and vertical motion
    /// are held by the bearings.
    Isolated,
}

/// Everything that defines the frame model, in SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrameSpec {
    /// Storey heights h_1..h_n, m.
    pub storey_heights_m: Vec<f64>,
    /// Concentrated floor masses m_1..m_n, kg.
    pub floor_masses_kg: Vec<f64>,
    /// Base plate mass m_b, kg (used only with [`BaseCondition::Isolated`]).
    pub base_mass_kg: f64,
    /// The columns' section and material, the totals of all columns.
    pub column: ColumnSection,
    /// How the levels' rotations are held (k_beta).
    pub restraint: LevelRestraint,
    /// Consistent or lumped column mass.
    pub column_mass: ColumnMass,
    /// Frame elements per storey (mesh refinement).
    pub elements_per_storey: usize,
}

/// What a global degree of freedom is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum DofKind {
    /// Horizontal translation (the paper's x direction), m.
    Lateral,
    /// Vertical translation, m.
    Axial,
    /// Rotation, rad.
    Rotation,
}

/// One global degree of freedom: its kind, the node's height above the base
/// (m) and, for level nodes, the level (0 = base, 1..n = floors).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Dof {
    /// Lateral, vertical or rotation.
    pub kind: DofKind,
    /// Height of the node above the base, m.
    pub height_m: f64,
    /// The level (0 = base, 1..n = floors) for a level node, None inside a column.
    pub level: Option<usize>,
}

/// Assembled mass and stiffness matrices of the frame, with the meaning of
/// every row.
#[derive(Debug, Clone)]
pub struct Assembled {
    /// Mass matrix, kg (kg m^2 on rotations).
    pub mass: DMatrix<f64>,
    /// Stiffness matrix, N/m (N m/rad on rotations).
    pub stiffness: DMatrix<f64>,
    /// The meaning of every row.
    pub dofs: Vec<Dof>,
    /// The base condition the matrices were assembled for.
    pub base: BaseCondition,
}

impl FrameSpec {
    /// Checks that the parameters describe a physical frame.
    pub fn validate(&self) -> Result<(), FrameError> {
        let n = self.storey_heights_m.len();
        if n == 0 {
            return Err(FrameError::Invalid("the frame needs at least one storey".into()));
        }
        if self.floor_masses_kg.len() != n {
            return Err(FrameError::Invalid(format!(
                "{} storey heights but {} floor masses",
                n,
                self.floor_masses_kg.len()
            )));
        }
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(FrameError::Invalid(format!("{name} must be positive and finite, got {v}")))
            }
        };
        for (i, h) in self.storey_heights_m.iter().enumerate() {
            positive(&format!("storey height h_{}", i + 1), *h)?;
        }
        for (i, m) in self.floor_masses_kg.iter().enumerate() {
            if !(m.is_finite() && *m >= 0.0) {
                return Err(FrameError::Invalid(format!("floor mass m_{} must be >= 0, got {m}", i + 1)));
            }
        }
        positive("E", self.column.e_pa)?;
        positive("I", self.column.i_m4)?;
        positive("A", self.column.a_m2)?;
        if !(self.column.mass_per_length_kg_m.is_finite() && self.column.mass_per_length_kg_m >= 0.0) {
            return Err(FrameError::Invalid("column mass per length must be >= 0".into()));
        }
        let k = match self.restraint {
            LevelRestraint::Grounded { k_nm_per_rad } | LevelRestraint::SemiRigidJoints { k_nm_per_rad } => {
                k_nm_per_rad
            }
        };
        if !(k.is_finite() && k >= 0.0) {
            return Err(FrameError::Invalid(format!("k_beta must be >= 0, got {k}")));
        }
        if self.elements_per_storey == 0 {
            return Err(FrameError::Invalid("elements_per_storey must be at least 1".into()));
        }
        Ok(())
    }

    /// Number of storeys n.
    pub fn storeys(&self) -> usize {
        self.storey_heights_m.len()
    }

    /// Assembles M and K for the given base condition.  Locked DOFs are left
    /// out, so the matrices are those of the free DOFs only.
    pub fn assemble(&self, base: BaseCondition) -> Result<Assembled, FrameError> {
        self.validate()?;
        let n = self.number_dofs(base);
        let (mut k, mut m) = self.element_matrices(&n);
        self.add_floors_and_springs(&n, &mut k, &mut m);
        Ok(Assembled { mass: m, stiffness: k, dofs: n.dofs, base })
    }

    /// The DOFs of the mesh: node heights and levels, each node's
    /// translations and each element end's rotation.
    fn number_dofs(&self, base: BaseCondition) -> Numbering {
        let ne = self.elements_per_storey;
        let n_nodes = self.storeys() * ne + 1;
        let semi_rigid = matches!(self.restraint, LevelRestraint::SemiRigidJoints { .. });

        let mut dofs: Vec<Dof> = Vec::new();
        let new_dof = |dofs: &mut Vec<Dof>, kind, height_m, level| {
            dofs.push(Dof { kind, height_m, level });
            Some(dofs.len() - 1)
        };

        // Node heights and levels.
        let mut heights = vec![0.0; n_nodes];
        let mut levels = vec![None; n_nodes];
        levels[0] = Some(0);
        for s in 0..self.storeys() {
            let h = self.storey_heights_m[s];
            for k in 1..=ne {
                let node = s * ne + k;
                heights[node] = heights[s * ne] + h * k as f64 / ne as f64;
            }
            levels[(s + 1) * ne] = Some(s + 1);
        }

        // Translational DOFs per node; `None` means locked.
        let mut x_of = vec![None; n_nodes];
        let mut y_of = vec![None; n_nodes];
        for node in 0..n_nodes {
            if node == 0 {
                if base == BaseCondition::Isolated {
                    x_of[0] = new_dof(&mut dofs, DofKind::Lateral, 0.0, Some(0));
                }
                continue;
            }
            x_of[node] = new_dof(&mut dofs, DofKind::Lateral, heights[node], levels[node]);
            y_of[node] = new_dof(&mut dofs, DofKind::Axial, heights[node], levels[node]);
        }
        // Rotation DOF at each element end.  Interior nodes share one; level
        // nodes share one unless the joints are semi-rigid (then each column
        // end has its own, sprung to a floor that does not rotate).  The base
        // plate never rotates.
        let n_el = n_nodes - 1;
        let mut rot_i = vec![None; n_el];
        let mut rot_j = vec![None; n_el];
        let mut shared_rot = vec![None; n_nodes];
        for node in 1..n_nodes {
            if levels[node].is_none() || !semi_rigid {
                shared_rot[node] = new_dof(&mut dofs, DofKind::Rotation, heights[node], levels[node]);
            }
        }
        let mut sprung: Vec<usize> = Vec::new();
        for e in 0..n_el {
            let (i, j) = (e, e + 1);
            rot_i[e] = if semi_rigid && levels[i].is_some() {
                let d = new_dof(&mut dofs, DofKind::Rotation, heights[i], levels[i]);
                sprung.push(d.unwrap());
                d
            } else {
                shared_rot[i]
            };
            rot_j[e] = if semi_rigid && levels[j].is_some() {
                let d = new_dof(&mut dofs, DofKind::Rotation, heights[j], levels[j]);
                sprung.push(d.unwrap());
                d
            } else {
                shared_rot[j]
            };
        }
        Numbering { dofs, heights, x_of, y_of, rot_i, rot_j, shared_rot, sprung }
    }

    /// The columns' stiffness and mass matrices, element by element.
    fn element_matrices(&self, n: &Numbering) -> (DMatrix<f64>, DMatrix<f64>) {
        let Numbering { dofs, heights, x_of, y_of, rot_i, rot_j, .. } = n;
        let n_el = heights.len() - 1;
        let nd = dofs.len();
        let mut k = DMatrix::zeros(nd, nd);
        let mut m = DMatrix::zeros(nd, nd);
        let ei = self.column.e_pa * self.column.i_m4;
        let ea = self.column.e_pa * self.column.a_m2;
        let mu = self.column.mass_per_length_kg_m;
        let consistent = self.column_mass == ColumnMass::Consistent;

        let scatter = |target: &mut DMatrix<f64>, map: &[Option<usize>], local: &dyn Fn(usize, usize) -> f64| {
            for (a, ga) in map.iter().enumerate() {
                let Some(ga) = ga else { continue };
                for (b, gb) in map.iter().enumerate() {
                    let Some(gb) = gb else { continue };
                    target[(*ga, *gb)] += local(a, b);
                }
            }
        };
        for e in 0..n_el {
            let (i, j) = (e, e + 1);
            let len = heights[j] - heights[i];
            let bend_map = [x_of[i], rot_i[e], x_of[j], rot_j[e]];
            let kb = element::bending_stiffness(ei, len);
            let mb = if consistent {
                element::bending_mass_consistent(mu, len)
            } else {
                element::bending_mass_lumped(mu, len)
            };
            scatter(&mut k, &bend_map, &|a, b| kb[(a, b)]);
            scatter(&mut m, &bend_map, &|a, b| mb[(a, b)]);
            let ax_map = [y_of[i], y_of[j]];
            let ka = element::axial_stiffness(ea, len);
            let ma = element::axial_mass(mu, len, consistent);
            scatter(&mut k, &ax_map, &|a, b| ka[(a, b)]);
            scatter(&mut m, &ax_map, &|a, b| ma[(a, b)]);
        }
        (k, m)
    }

    /// Floor masses on both translations of their level node, the base
    /// mass, and the rotational springs k_beta (Section 2).
    fn add_floors_and_springs(&self, n: &Numbering, k: &mut DMatrix<f64>, m: &mut DMatrix<f64>) {
        let Numbering { x_of, y_of, shared_rot, sprung, .. } = n;
        let ne = self.elements_per_storey;
        for s in 1..=self.storeys() {
            let node = s * ne;
            let mf = self.floor_masses_kg[s - 1];
            for d in [x_of[node], y_of[node]].into_iter().flatten() {
                m[(d, d)] += mf;
            }
        }
        if let Some(d) = x_of[0] {
            m[(d, d)] += self.base_mass_kg;
        }

        // The rotational springs k_beta (Section 2).
        match self.restraint {
            LevelRestraint::Grounded { k_nm_per_rad } => {
                for s in 1..=self.storeys() {
                    if let Some(d) = shared_rot[s * ne] {
                        k[(d, d)] += k_nm_per_rad;
                    }
                }
            }
            LevelRestraint::SemiRigidJoints { k_nm_per_rad } => {
                for &d in sprung {
                    k[(d, d)] += k_nm_per_rad;
                }
            }
        }
    }
}

/// How [`FrameSpec::assemble`] numbers the mesh's DOFs.
struct Numbering {
    dofs: Vec<Dof>,
    /// Height of each node, m.
    heights: Vec<f64>,
    /// Lateral DOF of each node; `None` where locked.
    x_of: Vec<Option<usize>>,
    /// Axial DOF of each node; `None` where locked.
    y_of: Vec<Option<usize>>,
    /// Rotation DOF at each element's lower end.
    rot_i: Vec<Option<usize>>,
    /// Rotation DOF at each element's upper end.
    rot_j: Vec<Option<usize>>,
    /// The rotation a node's elements share, where they share one.
    shared_rot: Vec<Option<usize>>,
    /// The column-end rotations sprung to their floor (semi-rigid joints).
    sprung: Vec<usize>,
}

impl Assembled {
    /// Index of the lateral DOF of each level 0..=n (`None` where locked).
    pub fn level_lateral_dofs(&self, storeys: usize) -> Vec<Option<usize>> {
        (0..=storeys)
            .map(|lvl| self.dofs.iter().position(|d| d.kind == DofKind::Lateral && d.level == Some(lvl)))
            .collect()
    }

    /// Influence vector Gamma of Eq. (1): 1 on every lateral DOF, 0 elsewhere.
    pub fn lateral_influence(&self) -> DVector<f64> {
        DVector::from_iterator(
            self.dofs.len(),
            self.dofs.iter().map(|d| if d.kind == DofKind::Lateral { 1.0 } else { 0.0 }),
        )
    }
}
