//! The uncertainty file (`data/uncertainty.toml`, or a user's own): which
//! values of the input files are uncertain, how (normal, uniform, or a
//! choice among discrete alternatives), and where each spread comes from.
//!
//! A parameter names its target as `file:path`, the path written as in the
//! TOML file: `building:frame.elasticity_modulus`,
//! `building:damping.zeta_exp[0]` (an element of a quantity's value array),
//! `study:design[*].mu_r` (every design at once, moved together),
//! `building:readings.rayleigh.at_measured_frequencies` (a reading). A
//! continuous distribution is centred on the file's own value, so the two
//! files cannot disagree about the nominal value; its unit must be the one
//! the file writes the quantity in.

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::UncertaintyError;

/// How many standard deviations a normal parameter may reach: the Sobol
/// points are 24-bit fractions, so |z| <= 5.4; the physical range is
/// checked over +-6 sigma, which covers every value a sample can take.
pub const NORMAL_REACH_SIGMA: f64 = 6.0;

/// The file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UncertaintyFile {
    /// How the samples are drawn.
    pub sampling: Sampling,
    /// The Sobol indices' design, if the file asks for them.
    pub sobol: Option<SobolSettings>,
    /// The uncertain parameters, in the order of the sample's dimensions.
    pub parameter: Vec<ParameterEntry>,
}

/// The sampling settings.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sampling {
    /// `sobol-owen`: the only method (see [`crate::sample`] for why).
    pub method: String,
    /// Seed of the Owen scrambling.
    pub seed: u32,
    /// Number of samples `reproduce` runs (a power of two).
    pub samples: usize,
    /// Why this count: the convergence figure's reading, in words.
    pub reason: String,
}

/// The Sobol indices' settings: how many base samples `reproduce` (or
/// `propagate --sobol` without a count) runs.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct SobolSettings {
    /// Base samples N of the Saltelli design: N (groups + 2) whole studies.
    pub base_samples: usize,
    /// Why this count, in words.
    pub reason: String,
}

/// One uncertain parameter as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterEntry {
    /// Short name shown in tables and figures (for example `E`).
    pub name: String,
    /// `file:path` of the value it perturbs.
    pub target: String,
    /// `normal`, `uniform` or `choice`.
    pub distribution: String,
    /// The unit of `std` or `half_width`: the unit the file writes the quantity in.
    pub unit: Option<String>,
    /// Standard deviation of a normal parameter, in `unit`.
    pub std: Option<f64>,
    /// Half-width of a uniform parameter, in `unit`.
    pub half_width: Option<f64>,
    /// The alternatives of a choice (the file's own value among them).
    pub values: Option<Vec<toml::Value>>,
    /// The group whose members the Sobol indices vary together (default:
    /// the parameter alone).
    pub group: Option<String>,
    /// Where the spread comes from.
    pub source: String,
}

/// A parameter's distribution, validated.
#[derive(Debug, Clone, PartialEq)]
pub enum Distribution {
    /// Normal about the file's value, standard deviation in the file's unit.
    Normal {
        /// Standard deviation.
        std: f64,
    },
    /// Uniform on the file's value +- `half_width`.
    Uniform {
        /// Half-width.
        half_width: f64,
    },
    /// Each alternative equally likely.
    Choice {
        /// The alternatives.
        values: Vec<toml::Value>,
    },
}

/// One step of a target path: a key, and an index into its array (or
/// into its quantity's value array) if written `key[i]` or `key[*]`.
#[derive(Debug, Clone, PartialEq)]
struct Step {
    key: String,
    index: Option<Index>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Index {
    One(usize),
    All,
}

/// A validated uncertain parameter.
#[derive(Debug, Clone)]
pub struct Parameter {
    /// Short name.
    pub name: String,
    /// The target as written.
    pub target: String,
    /// The file it perturbs (the part of the target before `:`).
    pub file: String,
    path: Vec<Step>,
    /// The distribution.
    pub distribution: Distribution,
    /// The unit of the spread (continuous parameters).
    pub unit: Option<String>,
    /// The file's value at the target (the first, for `[*]`).
    pub nominal: toml::Value,
    /// Its group in the Sobol indices (its own name when the file gives none).
    pub group: String,
    /// Where the spread comes from.
    pub source: String,
}

/// The uncertainty file, validated against the documents it perturbs.
#[derive(Debug, Clone)]
pub struct Spec {
    /// Sampling settings.
    pub sampling: Sampling,
    /// The parameters, one sample dimension each.
    pub parameters: Vec<Parameter>,
    /// The Sobol indices' settings, if the file gives them.
    pub sobol: Option<SobolSettings>,
}

impl Spec {
    /// Parses and validates `text` (from `origin`, named in errors) against
    /// the parsed input files `docs` (by the names targets use).
    pub fn parse(text: &str, origin: &str, docs: &BTreeMap<String, toml::Table>) -> Result<Spec, UncertaintyError> {
        let file: UncertaintyFile = toml::from_str(text).map_err(|e| {
            params::layout::error::<UncertaintyFile>(text, origin, params::template::UNCERTAINTY_TOML, e)
        })?;
        let bad = |field: String, reason: String| crate::invalid(origin, field, reason);
        if file.sampling.method != "sobol-owen" {
            return Err(bad(
                "sampling.method".into(),
                format!("`{}`: the only method is `sobol-owen`", file.sampling.method),
            ));
        }
        if !(1..=crate::sample::MAX_SAMPLES).contains(&file.sampling.samples) {
            return Err(bad(
                "sampling.samples".into(),
                format!("{} is outside 1..={}", file.sampling.samples, crate::sample::MAX_SAMPLES),
            ));
        }
        if file.parameter.len() > crate::sample::MAX_DIMENSIONS {
            return Err(bad("parameter".into(), format!("at most {} parameters", crate::sample::MAX_DIMENSIONS)));
        }
        let mut parameters: Vec<Parameter> = Vec::new();
        for (i, p) in file.parameter.iter().enumerate() {
            if parameters.iter().any(|q| q.name == p.name) {
                return Err(bad(format!("parameter[{i}] ({}).name", p.name), "the name is used twice".into()));
            }
            let new = parameter_of(i, p, docs, origin)?;
            // Two draws on one value: the second would silently overwrite the first.
            if let Some((j, q)) = parameters.iter().enumerate().find(|(_, q)| q.file == new.file && q.path == new.path)
            {
                return Err(bad(
                    format!("parameter[{i}] ({}).target", p.name),
                    format!(
                        "`{}` is the value parameter[{j}] ({}) already perturbs; perturb each value once",
                        p.target, q.name
                    ),
                ));
            }
            parameters.push(new);
        }
        if let Some(sobol) = &file.sobol
            && !(1..=crate::sample::MAX_SAMPLES).contains(&sobol.base_samples)
        {
            return Err(bad(
                "sobol.base_samples".into(),
                format!("{} is outside 1..={}", sobol.base_samples, crate::sample::MAX_SAMPLES),
            ));
        }
        Ok(Spec { sampling: file.sampling, parameters, sobol: file.sobol })
    }
}

/// Entry `i` of the file checked against the input files `docs`: its
/// target resolved, its distribution read, its spread, unit and physical
/// range (or its alternatives) checked against the file's own values.
fn parameter_of(
    i: usize,
    p: &ParameterEntry,
    docs: &BTreeMap<String, toml::Table>,
    origin: &str,
) -> Result<Parameter, UncertaintyError> {
    let bad = |field: String, reason: String| crate::invalid(origin, field, reason);
    let field = |f: &str| format!("parameter[{i}] ({}).{f}", p.name);
    let (doc_name, path_text) =
        p.target.split_once(':').ok_or_else(|| bad(field("target"), "write it as `file:path`".into()))?;
    let doc = docs.get(doc_name).ok_or_else(|| {
        bad(
            field("target"),
            format!("unknown file `{doc_name}` (known: {})", docs.keys().cloned().collect::<Vec<_>>().join(", ")),
        )
    })?;
    let path = parse_path(path_text).map_err(|r| bad(field("target"), r))?;
    let slots = resolve(doc, &path).map_err(|r| bad(field("target"), format!("`{}`: {r}", p.target)))?;
    let distribution = match (p.distribution.as_str(), p.std, p.half_width, &p.values) {
        ("normal", Some(std), None, None) => Distribution::Normal { std },
        ("uniform", None, Some(half_width), None) => Distribution::Uniform { half_width },
        ("choice", None, None, Some(values)) => Distribution::Choice { values: values.clone() },
        ("normal", ..) => return Err(bad(field("distribution"), "a normal parameter takes `std` only".into())),
        ("uniform", ..) => {
            return Err(bad(field("distribution"), "a uniform parameter takes `half_width` only".into()));
        }
        ("choice", ..) => return Err(bad(field("distribution"), "a choice takes `values` only".into())),
        (other, ..) => {
            return Err(bad(field("distribution"), format!("`{other}`: use normal, uniform or choice")));
        }
    };
    match &distribution {
        Distribution::Normal { .. } | Distribution::Uniform { .. } => {
            check_continuous(p, &distribution, &slots).map_err(|(f, r)| bad(field(f), r))?
        }
        Distribution::Choice { values } => check_choice(p, values, &slots).map_err(|(f, r)| bad(field(f), r))?,
    }
    Ok(Parameter {
        name: p.name.clone(),
        target: p.target.clone(),
        file: doc_name.to_string(),
        path,
        distribution,
        unit: p.unit.clone(),
        nominal: slots[0].value.clone(),
        group: p.group.clone().unwrap_or_else(|| p.name.clone()),
        source: p.source.clone(),
    })
}

/// A continuous parameter's spread, unit and reach against each of its
/// slots; an error is (field, reason).
fn check_continuous(
    p: &ParameterEntry,
    distribution: &Distribution,
    slots: &[Slot],
) -> Result<(), (&'static str, String)> {
    let s = match distribution {
        Distribution::Normal { std } => std,
        Distribution::Uniform { half_width } => half_width,
        Distribution::Choice { .. } => unreachable!("a continuous distribution"),
    };
    if !(s.is_finite() && *s > 0.0) {
        return Err(("spread", format!("{s}: a spread must be positive and finite")));
    }
    let unit = p.unit.as_deref().ok_or_else(|| ("unit", "a continuous parameter needs its unit".into()))?;
    let reach = match distribution {
        Distribution::Normal { std } => NORMAL_REACH_SIGMA * std,
        _ => *s,
    };
    for slot in slots {
        if slot.unit.as_deref() != Some(unit) {
            return Err((
                "unit",
                format!(
                    "`{unit}`, but the file writes `{}` in `{}`",
                    slot.unit.as_deref().unwrap_or("no unit"),
                    p.target
                ),
            ));
        }
        let x = slot
            .value
            .as_float()
            .or_else(|| slot.value.as_integer().map(|v| v as f64))
            .ok_or_else(|| ("target", format!("`{}` is not a number ({})", p.target, slot.value)))?;
        let (lo, hi) = physical_range(unit);
        if x - reach <= lo || x + reach >= hi {
            return Err((
                "distribution",
                format!(
                    "{} +- {reach} {unit} reaches outside the physical range ({lo}, {hi}) {unit} of `{}`",
                    x, p.target
                ),
            ));
        }
    }
    Ok(())
}

/// A choice's alternatives against each of its slots: at least two, the
/// file's own value among them, all of its type; an error is (field, reason).
fn check_choice(p: &ParameterEntry, values: &[toml::Value], slots: &[Slot]) -> Result<(), (&'static str, String)> {
    if values.len() < 2 {
        return Err(("values", "a choice needs at least two alternatives".into()));
    }
    for slot in slots {
        if !values.contains(&slot.value) {
            return Err((
                "values",
                format!("the file's own value {} of `{}` is not among the alternatives", slot.value, p.target),
            ));
        }
        if let Some(v) = values.iter().find(|v| v.type_str() != slot.value.type_str()) {
            return Err(("values", format!("{v} is not a {} like the file's value", slot.value.type_str())));
        }
    }
    Ok(())
}

/// Which parameters a run draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Set {
    /// The continuous parameters; the readings stay at the files' own.
    Parameters,
    /// Every parameter, the readings drawn among their alternatives too.
    All,
}

impl Set {
    /// Parses `parameters` or `all`.
    pub fn parse(text: &str) -> Result<Set, String> {
        match text {
            "parameters" => Ok(Set::Parameters),
            "all" => Ok(Set::All),
            other => Err(format!("set `{other}`: use `parameters` or `all`")),
        }
    }

    /// Its name as [`Set::parse`] reads it.
    pub fn name(self) -> &'static str {
        match self {
            Set::Parameters => "parameters",
            Set::All => "all",
        }
    }
}

impl Spec {
    /// The draws that leave every target at its file's value: no shift,
    /// and each choice at the file's own alternative.
    pub fn nominal_draws(&self) -> Vec<Draw> {
        self.parameters
            .iter()
            .map(|p| match &p.distribution {
                Distribution::Choice { values } => {
                    Draw::Choice(values.iter().position(|v| *v == p.nominal).unwrap_or(0))
                }
                _ => Draw::Shift(0.0),
            })
            .collect()
    }

    /// The groups of the Sobol indices, in the order they first appear:
    /// each name with its parameters' indices.
    pub fn groups(&self) -> Vec<(String, Vec<usize>)> {
        let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
        for (i, p) in self.parameters.iter().enumerate() {
            match groups.iter_mut().find(|(g, _)| *g == p.group) {
                Some((_, members)) => members.push(i),
                None => groups.push((p.group.clone(), vec![i])),
            }
        }
        groups
    }

    /// The spec of `set`: for [`Set::Parameters`], without the choices.
    pub fn of_set(&self, set: Set) -> Spec {
        let mut s = self.clone();
        if set == Set::Parameters {
            s.parameters.retain(|p| !matches!(p.distribution, Distribution::Choice { .. }));
        }
        s
    }
}

/// The range a quantity in `unit` cannot leave (open at both ends): every
/// quantity of these files is positive; a percentage is below 100 and an
/// angle below 90 degrees.
pub fn physical_range(unit: &str) -> (f64, f64) {
    match unit {
        "%" => (0.0, 100.0),
        "deg" => (0.0, 90.0),
        _ => (0.0, f64::INFINITY),
    }
}

fn parse_path(text: &str) -> Result<Vec<Step>, String> {
    let mut steps = Vec::new();
    for part in text.split('.') {
        let (key, index) = match part.split_once('[') {
            None => (part, None),
            Some((key, rest)) => {
                let inner =
                    rest.strip_suffix(']').ok_or_else(|| format!("`{part}`: an index is written `[i]` or `[*]`"))?;
                let index = if inner == "*" {
                    Index::All
                } else {
                    Index::One(inner.parse().map_err(|_| format!("`{part}`: `{inner}` is not an index"))?)
                };
                (key, Some(index))
            }
        };
        if key.is_empty() {
            return Err(format!("`{text}` has an empty key"));
        }
        steps.push(Step { key: key.to_string(), index });
    }
    Ok(steps)
}

/// A value a target reaches, with the unit of its quantity.
struct Slot {
    value: toml::Value,
    unit: Option<String>,
}

fn resolve(doc: &toml::Table, path: &[Step]) -> Result<Vec<Slot>, String> {
    let mut doc = toml::Value::Table(doc.clone());
    let mut out = Vec::new();
    visit(&mut doc, path, None, &mut |v, unit| {
        out.push(Slot { value: v.clone(), unit: unit.map(str::to_string) });
        Ok(())
    })?;
    if out.is_empty() {
        return Err("reaches no value".into());
    }
    Ok(out)
}

/// What [`visit`] calls on each value it reaches, with the unit of the
/// quantity the value belongs to.
type Visitor<'a> = dyn FnMut(&mut toml::Value, Option<&str>) -> Result<(), String> + 'a;

/// Calls `f` on every value `path` reaches under `node` (with the unit of
/// the quantity it belongs to, if any).
fn visit(node: &mut toml::Value, path: &[Step], unit: Option<&str>, f: &mut Visitor) -> Result<(), String> {
    let Some((step, rest)) = path.split_first() else {
        // A quantity `{ value, unit }` stands for its value.
        if let Some(t) = node.as_table_mut()
            && t.contains_key("value")
        {
            let unit = t.get("unit").and_then(|u| u.as_str()).map(str::to_string);
            let v = t.get_mut("value").expect("checked");
            return f(v, unit.as_deref());
        }
        return f(node, unit);
    };
    let table = node.as_table_mut().ok_or_else(|| format!("`{}` is under a value that is not a table", step.key))?;
    let child = table.get_mut(&step.key).ok_or_else(|| format!("no key `{}`", step.key))?;
    let Some(index) = step.index else {
        return visit(child, rest, unit, f);
    };
    // `key[i]` indexes an array of tables, or the value array of a quantity.
    let (array, unit): (&mut Vec<toml::Value>, Option<String>) = match child {
        toml::Value::Array(a) => (a, unit.map(str::to_string)),
        toml::Value::Table(t) => {
            let unit = t.get("unit").and_then(|u| u.as_str()).map(str::to_string);
            match t.get_mut("value") {
                Some(toml::Value::Array(a)) => (a, unit),
                _ => return Err(format!("`{}` is not an array", step.key)),
            }
        }
        _ => return Err(format!("`{}` is not an array", step.key)),
    };
    let n = array.len();
    match index {
        Index::One(i) => {
            let item = array.get_mut(i).ok_or_else(|| format!("`{}[{i}]`: the array has {n} elements", step.key))?;
            visit(item, rest, unit.as_deref(), f)
        }
        Index::All => {
            for item in array.iter_mut() {
                visit(item, rest, unit.as_deref(), f)?;
            }
            Ok(())
        }
    }
}

/// What one sample sets a parameter to.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Draw {
    /// A continuous parameter moved by this much from the file's value, in its unit.
    Shift(f64),
    /// A choice: the index of the alternative.
    Choice(usize),
}

impl Draw {
    /// The draw as one number (the shift, or the alternative's index), for
    /// rank statistics.
    pub fn as_f64(self) -> f64 {
        match self {
            Draw::Shift(x) => x,
            Draw::Choice(i) => i as f64,
        }
    }
}

impl Parameter {
    /// The draw of this parameter for a point `u` of (0, 1).
    pub fn draw(&self, u: f64) -> Draw {
        match &self.distribution {
            Distribution::Normal { std } => Draw::Shift(std * crate::sample::standard_normal_quantile(u)),
            Distribution::Uniform { half_width } => Draw::Shift(half_width * (2.0 * u - 1.0)),
            Distribution::Choice { values } => Draw::Choice(((u * values.len() as f64) as usize).min(values.len() - 1)),
        }
    }

    /// Sets the target in `doc` (a document of the parameter's file) as
    /// `draw` says: every value the target reaches moves by the same shift
    /// (a `[*]` target moves together), or takes the chosen alternative.
    pub fn apply(&self, doc: &mut toml::Table, draw: Draw) -> Result<(), UncertaintyError> {
        let mut node = toml::Value::Table(std::mem::take(doc));
        let result = visit(&mut node, &self.path, None, &mut |v, _| {
            *v = match (draw, &self.distribution) {
                (Draw::Shift(dx), _) => {
                    let x = v.as_float().or_else(|| v.as_integer().map(|i| i as f64)).ok_or("not a number")?;
                    toml::Value::Float(x + dx)
                }
                (Draw::Choice(i), Distribution::Choice { values }) => values[i].clone(),
                (Draw::Choice(_), _) => return Err("a choice drawn for a continuous parameter".into()),
            };
            Ok(())
        });
        if let toml::Value::Table(t) = node {
            *doc = t;
        }
        result.map_err(|reason| UncertaintyError::Apply { parameter: self.name.clone(), reason })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn docs() -> BTreeMap<String, toml::Table> {
        let building: toml::Table = toml::from_str(
            r#"
            [frame]
            elasticity_modulus = { value = 65.4, unit = "GPa", source = "x" }
            floor_masses = { value = [1.0, 1.5], unit = "kg", source = "x" }
            [damping]
            zeta_exp = { value = [0.59, 0.52], unit = "%", source = "x" }
            [readings]
            rayleigh = { modes = [1, 2], at_measured_frequencies = false }
            "#,
        )
        .unwrap();
        let study: toml::Table = toml::from_str(
            r#"
            [[design]]
            mu_r = { value = 0.0054, unit = "1", source = "x" }
            [[design]]
            mu_r = { value = 0.0060, unit = "1", source = "x" }
            "#,
        )
        .unwrap();
        [("building".to_string(), building), ("study".to_string(), study)].into()
    }

    fn spec(params: &str) -> Result<Spec, UncertaintyError> {
        let text = format!("[sampling]\nmethod = \"sobol-owen\"\nseed = 1\nsamples = 8\nreason = \"test\"\n{params}");
        Spec::parse(&text, "test.toml", &docs())
    }

    #[test]
    fn targets_reach_quantities_elements_all_designs_and_readings() {
        let s = spec(
            r#"
            [[parameter]]
            name = "E"
            target = "building:frame.elasticity_modulus"
            distribution = "normal"
            unit = "GPa"
            std = 0.4
            source = "s"
            [[parameter]]
            name = "m2"
            target = "building:frame.floor_masses[1]"
            distribution = "uniform"
            unit = "kg"
            half_width = 0.05
            source = "s"
            [[parameter]]
            name = "mu_r"
            target = "study:design[*].mu_r"
            distribution = "uniform"
            unit = "1"
            half_width = 0.0004
            source = "s"
            [[parameter]]
            name = "anchor"
            target = "building:readings.rayleigh.at_measured_frequencies"
            distribution = "choice"
            values = [false, true]
            source = "s"
            "#,
        )
        .unwrap();
        let mut d = docs();
        s.parameters[0].apply(d.get_mut("building").unwrap(), Draw::Shift(0.6)).unwrap();
        s.parameters[1].apply(d.get_mut("building").unwrap(), Draw::Shift(-0.5)).unwrap();
        s.parameters[2].apply(d.get_mut("study").unwrap(), Draw::Shift(0.0001)).unwrap();
        s.parameters[3].apply(d.get_mut("building").unwrap(), Draw::Choice(1)).unwrap();
        let b = &d["building"];
        assert_eq!(b["frame"]["elasticity_modulus"]["value"].as_float(), Some(66.0));
        assert_eq!(b["frame"]["floor_masses"]["value"].as_array().unwrap()[1].as_float(), Some(1.0));
        assert_eq!(b["frame"]["floor_masses"]["value"].as_array().unwrap()[0].as_float(), Some(1.0), "only [1] moves");
        assert_eq!(b["readings"]["rayleigh"]["at_measured_frequencies"].as_bool(), Some(true));
        let mu: Vec<f64> =
            d["study"]["design"].as_array().unwrap().iter().map(|t| t["mu_r"]["value"].as_float().unwrap()).collect();
        assert!((mu[0] - 0.0055).abs() < 1e-15 && (mu[1] - 0.0061).abs() < 1e-15, "[*] moves every design: {mu:?}");
    }

    fn error_of(params: &str) -> String {
        spec(params).unwrap_err().to_string()
    }

    #[test]
    fn one_value_is_perturbed_once() {
        let p = |name: &str| {
            format!(
                "[[parameter]]\nname = \"{name}\"\ntarget = \"building:frame.elasticity_modulus\"\ndistribution = \"normal\"\nunit = \"GPa\"\nstd = 0.4\nsource = \"s\"\n"
            )
        };
        let e = error_of(&format!("{}{}", p("E"), p("E2")));
        assert!(e.contains("parameter[1] (E2).target") && e.contains("parameter[0] (E) already perturbs"), "{e}");
    }

    #[test]
    fn bad_parameters_are_errors_that_name_the_parameter() {
        let one = |target: &str, rest: &str| {
            format!("[[parameter]]\nname = \"p\"\ntarget = \"{target}\"\nsource = \"s\"\n{rest}")
        };
        let e = error_of(&one("building:frame.youngs_modulus", "distribution = \"normal\"\nunit = \"GPa\"\nstd = 1.0"));
        assert!(
            e.contains("test.toml") && e.contains("parameter[0] (p)") && e.contains("no key `youngs_modulus`"),
            "{e}"
        );
        let e = error_of(&one("roof:frame.x", "distribution = \"normal\"\nunit = \"GPa\"\nstd = 1.0"));
        assert!(e.contains("unknown file `roof`"), "{e}");
        let e = error_of(&one(
            "building:frame.elasticity_modulus",
            "distribution = \"normal\"\nunit = \"GPa\"\nstd = -1.0",
        ));
        assert!(e.contains("spread must be positive"), "{e}");
        let e = error_of(&one(
            "building:frame.elasticity_modulus",
            "distribution = \"normal\"\nunit = \"GPa\"\nstd = 20.0",
        ));
        assert!(e.contains("outside the physical range"), "{e}");
        let e = error_of(&one(
            "building:damping.zeta_exp[0]",
            "distribution = \"uniform\"\nunit = \"%\"\nhalf_width = 0.7",
        ));
        assert!(e.contains("outside the physical range"), "{e}");
        let e =
            error_of(&one("building:frame.elasticity_modulus", "distribution = \"normal\"\nunit = \"Pa\"\nstd = 1.0"));
        assert!(e.contains("the file writes `GPa` in `building:frame.elasticity_modulus`"), "{e}");
        let e =
            error_of(&one("building:frame.floor_masses[5]", "distribution = \"normal\"\nunit = \"kg\"\nstd = 0.01"));
        assert!(e.contains("the array has 2 elements"), "{e}");
        let e = error_of(&one(
            "building:readings.rayleigh.at_measured_frequencies",
            "distribution = \"choice\"\nvalues = [true, 1]",
        ));
        assert!(e.contains("not among the alternatives"), "{e}");
        let e = error_of(&one(
            "building:frame.elasticity_modulus",
            "distribution = \"lognormal\"\nunit = \"GPa\"\nstd = 1.0",
        ));
        assert!(e.contains("use normal, uniform or choice"), "{e}");
    }
}
