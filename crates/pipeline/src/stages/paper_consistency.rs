//! The paper's numbers checked against each other where its other numbers
//! (our inputs, as it prints them) determine them: the column blades that
//! the printed I and A imply, half the adjusted E against the flexural
//! test's modulus ("approximately twice"), the number of earthquake
//! inputs. A failure here is a finding about the paper, stated in the
//! ledger, not a deviation of ours.

use params::building_file::SectionReading;

use super::common::{StageOutput, reproduced};
use crate::Inputs;

const CODE: &str = "crates/pipeline/src/stages/paper_consistency.rs";

/// The four rectangular blades that the printed I and A of the columns
/// imply: with A = n b t and I = n b t^3 / 12, t = sqrt(12 I / A) and b =
/// A / (n t); returns (b, t) in mm.
fn blades_mm(i_m4: f64, a_m2: f64, blades: f64) -> (f64, f64) {
    let t = (12.0 * i_m4 / a_m2).sqrt();
    (1e3 * a_m2 / (blades * t), 1e3 * t)
}

/// The consistency values, each under its ledger id.
pub fn run(inputs: &Inputs) -> anyhow::Result<StageOutput> {
    let f = &inputs.building().si;
    let blades = f.column_count;
    // The printed I and A are the columns' totals under the chosen reading;
    // per column they are divided by the count first.
    let per = match inputs.building().readings.section {
        SectionReading::TotalOfColumns => 1.0,
        SectionReading::PerColumn => blades,
    };
    let i_total = f.moment_of_inertia_m4 * per;
    let a_total = f.area_m2 * per;
    let (b, t) = blades_mm(i_total, a_total, blades);
    let e_gpa = f.elasticity_modulus_pa / 1e9;
    let earthquakes: usize = inputs.study().record.iter().map(|r| r.earthquakes.len()).sum();
    let code = |what: &str| format!("{CODE}: {what}");
    Ok(StageOutput {
        bands: Vec::new(),
        sections: vec![],
        reproduced: vec![
            reproduced("text/frame/column_width", b, "table1", &code("b = A / (4 t) of the printed I and A")),
            reproduced("text/frame/column_thickness", t, "table1", &code("t = sqrt(12 I / A) of the printed I and A")),
            reproduced("text/flexural/modulus", e_gpa / 2.0, "table1", &code("half the adjusted E")),
            reproduced(
                "text/study/record_count",
                earthquakes as f64,
                "table2",
                &code("earthquakes of data/study.toml"),
            ),
        ],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blades_of_a_known_section() {
        // Four 20 x 3 mm blades: A = 240 mm^2, I = 4 * 20 * 27 / 12 = 180 mm^4.
        let (b, t) = blades_mm(180e-12, 240e-6, 4.0);
        assert!((b - 20.0).abs() < 1e-9 && (t - 3.0).abs() < 1e-9, "{b} x {t}");
    }
}
