//! The fixed-base sway modes of a frame described in code: a three-storey
//! steel frame with semi-rigid joints, its frequencies and mode shapes, and
//! the Rayleigh damping anchored to 2 % in the first two modes.
//!
//! `cargo run --example frame_modes`

use roller_isolation::frame::{ColumnMass, ColumnSection, FrameSpec, LevelRestraint, Rayleigh};
use roller_isolation::model::Building;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let spec = FrameSpec {
        storey_heights_m: vec![3.5, 3.0, 3.0],
        floor_masses_kg: vec![24_000.0, 22_000.0, 16_000.0],
        base_mass_kg: 20_000.0,
        // Four HEB 240 columns, E = 210 GPa: I = 4 x 1.126e-4 m^4, A = 4 x 1.06e-2 m^2.
        column: ColumnSection {
            e_pa: 210e9,
            i_m4: 4.0 * 1.126e-4,
            a_m2: 4.0 * 1.06e-2,
            mass_per_length_kg_m: 4.0 * 83.2,
        },
        // Beams stiff enough to hold each level's rotation through a spring of 1e9 N m/rad.
        restraint: LevelRestraint::Grounded { k_nm_per_rad: 1e9 },
        column_mass: ColumnMass::Lumped,
        elements_per_storey: 4,
    };
    let building = Building::new(spec, |omegas| Ok(Rayleigh::from_anchors(omegas[0], 0.02, omegas[1], 0.02)?))?;
    println!("{} storeys, {:.0} kg above the bearings", building.storeys(), building.total_mass_kg);
    for (i, m) in building.modes.iter().enumerate() {
        let top = m.floor_shape.last().copied().unwrap_or(1.0);
        let shape: Vec<String> = m.floor_shape.iter().map(|v| format!("{:+.3}", v / top)).collect();
        println!("mode {}: {:7.3} Hz, shape (floors 1..n, top = 1) [{}]", i + 1, m.frequency_hz, shape.join(", "));
    }
    let r = building.rayleigh;
    println!("Rayleigh damping: alpha = {:.4} 1/s, beta = {:.3e} s", r.alpha_per_s, r.beta_s);
    Ok(())
}
