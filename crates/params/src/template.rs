//! Starting files for someone's own building: a frame and a bearing in the
//! layout of `data/building.toml` and `data/bearing.toml`, filled with the
//! paper's laboratory frame and bearing, with every field explained for a
//! reader who has not read the paper.  `roller-isolation init` writes them.
//!
//! The four-storey frame is the paper's frame exactly (`crates/model/tests/template.rs` checks
//! that it builds the model of `data/building.toml`); another number of
//! storeys repeats its storey and floor.

use crate::ParamError;

/// The paper's storey heights h1..h4, m (Section 3.2).
const PAPER_HEIGHTS_M: [f64; 4] = [0.1923, 0.1946, 0.1949, 0.1942];
/// The paper's floor masses m1..m3, kg (Section 3.2), and m4 = m1, the
/// reading of the unprinted top mass that scores best on Table 1.
const PAPER_MASSES_KG: [f64; 4] = [1.023, 1.5217, 1.5213, 1.023];

/// The most storeys a frame file may have (and `init` writes): a
/// 200-storey frame's runs hold matrices of some 10^5 entries and take
/// seconds; a 2000-storey one asked for 4.6 GB before any check.
pub const MAX_STOREYS: usize = 200;

/// A frame file for a frame of `storeys` storeys (1 to 200).  Four storeys
/// give the paper's frame; others repeat its mean storey (0.194 m) and its
/// floors (a bare 1.023 kg plate at the first floor and the top, 1.52 kg
/// plates with an added mass between).
pub fn building_toml(storeys: usize) -> Result<String, ParamError> {
    let most = MAX_STOREYS;
    if !(2..=most).contains(&storeys) {
        return Err(ParamError::Invalid {
            field: "storeys".into(),
            reason: format!(
                "{storeys}: a frame file is written for 2 to {most} storeys (the templates' Rayleigh damping is set on the first two lateral modes, which one storey does not have)"
            ),
        });
    }
    let (heights, masses, source): (Vec<f64>, Vec<f64>, String) = if storeys == 4 {
        (PAPER_HEIGHTS_M.to_vec(), PAPER_MASSES_KG.to_vec(), "the paper's frame (Section 3.2)".into())
    } else {
        let masses = (0..storeys).map(|l| if l == 0 || l + 1 == storeys { PAPER_MASSES_KG[0] } else { 1.52 }).collect();
        (vec![0.194; storeys], masses, format!("template: the paper's storey, repeated for {storeys} storeys"))
    };
    let list = |v: &[f64]| v.iter().map(|x| format!("{x}")).collect::<Vec<_>>().join(", ");
    Ok(format!(
        r#"# Your frame, in the layout of data/building.toml.  Written by
# `roller-isolation init` with the paper's laboratory frame: replace the
# values with yours.  Every quantity is {{ value, unit, source }}; units are
# converted and checked (m, mm, cm; kg, g, t; Pa, MPa, GPa; m^4, mm^4;
# m^2, mm^2; kg/m^3, t/m^3, g/cm^3; N m/rad, kN m/rad; Hz; %).

[frame]
# One height per storey, bottom first: the number of storeys is their count.
storey_heights = {{ value = [{heights}], unit = "m", source = "{source}" }}
# One lumped mass per floor, bottom first, the top floor included
# (readings.top_mass = "given").
floor_masses = {{ value = [{masses}], unit = "kg", source = "{source}" }}
# The base plate: it moves only when the building stands on bearings.
base_mass = {{ value = 2.2, unit = "kg", source = "the paper's base plate (Section 3.2)" }}
# The columns of a storey together (readings.section = "total-of-columns"):
# Young's modulus, the sum of the columns' second moments of area about
# the axis of sway, the sum of their cross-section areas.
elasticity_modulus = {{ value = 65.4, unit = "GPa", source = "the paper's adjusted E (Section 3.2)" }}
moment_of_inertia = {{ value = 19.74e-11, unit = "m^4", source = "the paper's four columns (Section 3.2)" }}
area = {{ value = 2.54e-4, unit = "m^2", source = "the paper's four columns (Section 3.2)" }}
# The columns' material density; with the area it gives their mass per
# length, lumped at the floors (readings.column_mass).
density = {{ value = 1800.0, unit = "kg/m^3", source = "the paper's columns (Section 3.2)" }}
# A rotational spring at every level from the columns to the ground: the
# floors' restraint of the columns' rotation (a large value: rigid floors).
k_beta = {{ value = 7.5e4, unit = "N m/rad", source = "the paper's frame (Section 3.2)" }}
column_count = {{ value = 4.0, unit = "1", source = "the paper's frame (Section 3.1)" }}
# Beam elements per storey (a discretisation choice: 4 converges the
# paper's frequencies to 0.01 %).
elements_per_storey = 4

[damping]
# Measured damping ratios of the first sway modes; the Rayleigh matrix
# C = alpha M + beta K matches two of them (readings.rayleigh.modes) at the
# model's own frequencies.  To anchor at measured frequencies instead, add
# f_exp = {{ value = [f1, f2, ...], unit = "Hz", source = "..." }} and set
# readings.rayleigh.at_measured_frequencies = true.
zeta_exp = {{ value = [0.59, 0.52], unit = "%", source = "the paper's modes 1 and 2 (Table 1)" }}

[readings]
# How the numbers above are read.  Keep these for a frame described as
# above; data/building.toml holds the readings of the paper's printed
# values, which the report scores.
top_mass = "given"
density = "volumetric-kg-per-m3"
section = "total-of-columns"
k_beta = "grounded-per-level"
column_mass = "lumped"
rayleigh = {{ modes = [1, 2], at_measured_frequencies = false }}
"#,
        heights = list(&heights),
        masses = list(&masses),
    ))
}

/// A bearing file: the paper's roller bearing under its building
/// (Section 5.1), with the solver's tolerances.
pub const BEARING_TOML: &str = r#"# Your roller bearings, in the layout of data/bearing.toml.  Written by
# `roller-isolation init` with the paper's bearing: replace the values with
# yours.  `simulate` and `study` read [isolated], [bearing] capacity,
# [solver] and [readings].

[isolated]
# The bearings under the building.
theta = { value = 5.0, unit = "deg", source = "the paper's bearing: slope of the rolling surfaces (Section 5.1)" }
mu_r = { value = 0.0054, unit = "1", source = "the paper's bearing: rolling friction coefficient (Section 5.1)" }
d = { value = 1.20, unit = "mm", source = "the paper's bearing: pre-slip displacement of the friction law, Eq. (5)" }
# Used by the reproduction's tests of the building on bearings only.
u0 = { value = 0.025, unit = "m", source = "the paper's pull test (Section 5.1)" }
fv_duration = { value = 8.0, unit = "s", source = "the paper's pull test" }
random_band_max = { value = 6.0, unit = "Hz", source = "the paper's random test (Section 5.1)" }
random_rms = { value = 0.05, unit = "g0", source = "the paper's random test" }
random_duration = { value = 20.0, unit = "s", source = "the paper's random test" }
random_seed = { value = 20140101.0, unit = "1", source = "the paper's random test" }

[bearing]
# The displacement the bearing allows: a run beyond it is flagged.
capacity = { value = 70.0, unit = "mm", source = "the paper's bearing (Section 4.1)" }
# The bearing tested alone (the reproduction's Figs. 8-10 only).
theta = { value = 5.0, unit = "deg", source = "the paper's bearing (Section 4.1)" }
d = { value = 1.20, unit = "mm", source = "the paper's bearing (Section 4.1)" }
roller_mass = { value = 84.67, unit = "g", source = "the paper's rollers (Section 4.1)" }

[characterisation]
# The laboratory tests of one bearing (the paper's Figs. 8-10): not read by
# `simulate` or `study`; keep them as they are.
equivalent_mass = { value = 7.58, unit = "kg", source = "Section 4.1" }
cycle_amplitude = { value = 35.0, unit = "mm", source = "Section 4.1" }
fv_initial_displacement = { value = 35.0, unit = "mm", source = "Section 4.1" }
fv_mu_r = { value = 0.005, unit = "1", source = "Section 4.1" }
fv_duration = { value = 10.0, unit = "s", source = "Section 4.1" }
fov_frequency = { value = 3.0, unit = "Hz", source = "Section 4.1" }
fov_amplitude = { value = 0.11, unit = "g0", source = "Section 4.1" }
fov_duration = { value = 5.0, unit = "s", source = "Section 4.1" }

[solver]
# exact (the default): the piecewise-linear equations solved region by region,
# no tolerance; trbdf2: adaptive TR-BDF2 at rtol and atol (displacements in m,
# velocities in m/s), the cross-check. And the interval of the histories written.
method = "exact"
rtol = { value = 1e-6, unit = "1", source = "the reproduction's tolerance" }
atol = { value = 1e-9, unit = "1", source = "the reproduction's tolerance" }
output_interval = { value = 0.002, unit = "s", source = "500 Hz, the paper's sampling" }

[readings]
# friction: the rollers' sign function, "pre-slip" (Eq. 5, with d) or
# "velocity-threshold"; sliding_friction: that of a sliding device
# (`--sliding-force-n`); isolated_mass: what the bearings carry,
# "structure-total" (base plate, floors and columns); isolated_damping:
# "rayleigh-whole" (the frame's Rayleigh damping, the base included) or
# "superstructure-relative" (on the floors' motion relative to the base
# only); pull: what `--free` displaces,
# "whole-building" or "base-only".
friction = "pre-slip"
sliding_friction = "velocity-threshold"
characterisation_mass = "equivalent-mass"
isolated_mass = "structure-total"
fov_acceleration = "absolute"
pull = "whole-building"
isolated_damping = "rayleigh-whole"
"#;

/// The two synthetic records `init` writes beside [`STUDY_TOML`], each with
/// two components: (file under `records/`, description). They are not
/// earthquakes: band-limited noise under an earthquake-like envelope, so that
/// a study and a propagation run before you have records of your own.
pub const SYNTHETIC_RECORDS: [(&str, &str); 4] = [
    ("records/synthetic-1a.AT2", "SYNTHETIC record 1, component a (not an earthquake)"),
    ("records/synthetic-1b.AT2", "SYNTHETIC record 1, component b (not an earthquake)"),
    ("records/synthetic-2a.AT2", "SYNTHETIC record 2, component a (not an earthquake)"),
    ("records/synthetic-2b.AT2", "SYNTHETIC record 2, component b (not an earthquake)"),
];

/// A study file in the layout of data/study.toml, for `propagate` (and as
/// the description of a study): the synthetic records `init` writes, the
/// paper's three designs, the paper's readings. Every field explained.
pub const STUDY_TOML: &str = r#"# Your parametric study, in the layout of data/study.toml (Section 5.2,
# Table 2).  Written by `roller-isolation init`; `propagate` reads it with
# frame.toml and bearing.toml.  The records below are SYNTHETIC (band-limited
# noise under an earthquake-like envelope, written by init so that the study
# runs at once): replace them with PEER .AT2 records of your own.

# One entry per record: a key, the two earthquake numbers it gives (as
# recorded, and with its time step reduced by readings.compression_factor),
# a name, and its two horizontal components (paths relative to this file;
# readings.components says which one the study uses).
[[record]]
key = "synthetic_1"
earthquakes = [1, 2]
name = "SYNTHETIC record 1 (not an earthquake)"
components = ["records/synthetic-1a.AT2", "records/synthetic-1b.AT2"]

[[record]]
key = "synthetic_2"
earthquakes = [3, 4]
name = "SYNTHETIC record 2 (not an earthquake)"
components = ["records/synthetic-2a.AT2", "records/synthetic-2b.AT2"]

# The bearing designs compared with the fixed base: slope, rolling
# friction, and the sliding device's friction force (0: none).
[[design]]
key = "theta5"
label = "theta = 5 deg"
theta = { value = 5.0, unit = "deg", source = "the paper's bearing (Section 5.2)" }
mu_r = { value = 0.0054, unit = "1", source = "the paper's calibrated rolling friction (Section 5.1)" }
sliding_force = { value = 0.0, unit = "N", source = "no dissipation device" }

[[design]]
key = "theta2"
label = "theta = 2 deg"
theta = { value = 2.0, unit = "deg", source = "the paper's gentler slope (Section 5.2)" }
mu_r = { value = 0.0054, unit = "1", source = "Section 5.1" }
sliding_force = { value = 0.0, unit = "N", source = "no dissipation device" }

[[design]]
key = "theta2_fds"
label = "theta = 2 deg + sliding device"
theta = { value = 2.0, unit = "deg", source = "Section 5.2" }
mu_r = { value = 0.0054, unit = "1", source = "Section 5.1" }
sliding_force = { value = 0.8, unit = "N", source = "the paper's device, f_Ds = 0.8 N (Section 5.2)" }

[solver]
# exact (the default): the isolated runs solved region by region, no
# tolerance; trbdf2: adaptive TR-BDF2 at rtol and atol (displacements in m).
method = "exact"
rtol = { value = 1e-6, unit = "1", source = "the reproduction's tolerance" }
atol = { value = 1e-9, unit = "1", source = "rtol times 1 mm" }

[readings]
# components: per record, which of its two components the study uses (1 or
# 2); compression_factor: the time-step reduction of the second earthquake
# of each record; compression_candidates: the factors a reading score may
# try (the first is enough here); ub_divisor: what u_b is divided by,
# "peak-ground-displacement-as-recorded" or "peak-ground-displacement";
# shear: "elastic" or "inertial"; damping: must equal bearing.toml's
# readings.isolated_damping.
components = [1, 1]
compression_factor = 2.0
compression_candidates = [2.0]
ub_divisor = "peak-ground-displacement-as-recorded"
shear = "elastic"
damping = "rayleigh-whole"
"#;

/// An uncertainty file in the layout of data/uncertainty.toml, for
/// `propagate`: the frame's modulus and damping, and the bearing's friction
/// and pre-slip displacement, with spreads of the paper's tests. Every field
/// explained.
pub const UNCERTAINTY_TOML: &str = r#"# How uncertain the study's inputs are, in the layout of
# data/uncertainty.toml.  Written by `roller-isolation init`: replace each
# spread and its source with what your own tests say.
#
# Each parameter perturbs one value of frame.toml ("building:"),
# bearing.toml ("bearing:") or study.toml ("study:"), the path as written
# there (`[i]` picks a list's entry, `design[*]` every design).  A normal
# distribution takes `std`, a uniform one `half_width`, both in `unit`, and
# is centred on the file's own value.

[sampling]
# Owen-scrambled Sobol points; `samples` whole studies, each rebuilding the
# frame and running every record and design.
method = "sobol-owen"
seed = 1
samples = 16
reason = "a first look: 16 samples give the bands' order of magnitude in minutes; raise it (and shard the run) once the bands matter"

[sobol]
# Sobol indices (`propagate --sobol`): N base samples cost N (groups + 2)
# whole studies, a group being the parameters that share a `group` (or one
# parameter alone).
base_samples = 8
reason = "a first look at which group matters; the confidence intervals say when N must grow"

[[parameter]]
name = "E"
target = "building:frame.elasticity_modulus"
distribution = "normal"
unit = "GPa"
std = 0.387
source = "the paper's spread of f1 between impacts (0.29 %) through d ln f1 / d ln E = 0.5: replace with your identification's"

[[parameter]]
name = "zeta_1"
target = "building:damping.zeta_exp[0]"
distribution = "normal"
unit = "%"
std = 0.03
source = "the paper's spread of zeta_1 between impacts (Table 1)"

[[parameter]]
name = "mu_r"
target = "study:design[*].mu_r"
distribution = "uniform"
unit = "1"
half_width = 0.0004
group = "bearing"
source = "the paper's two calibrations of the rollers, 0.005 and 0.0054 (Sections 4.1, 5.1)"

[[parameter]]
name = "d"
target = "bearing:isolated.d"
distribution = "uniform"
unit = "mm"
half_width = 0.05
group = "bearing"
source = "the pre-slip displacement read from the paper's force-displacement cycles to 0.05 mm (Section 4.1)"
"#;
