//! Errors as JSON (`--format json`), for scripts that act on them: one
//! object on stderr, `{"error": {"code", "file", "field", "line",
//! "message", "problems", "causes"}}`. The code names the kind of mistake
//! (`layout`, `invalid-field`, `wrong-unit`, `toml`, `usage`, ...), so a
//! script need not parse the message; `file`, `field`, `option` and `line`
//! are null where the error has none.

use serde_json::{Value, json};

/// What a parameter-file error says, field by field.
fn param_parts(e: &params::ParamError) -> (&'static str, Option<String>, Option<String>, Vec<String>) {
    use params::ParamError as P;
    match e {
        P::Toml { origin, .. } => ("toml", Some(origin.clone()), None, Vec::new()),
        P::Layout { origin, problems } => ("layout", Some(origin.clone()), None, problems.clone()),
        P::WrongUnit { field, .. } => ("wrong-unit", None, Some(field.clone()), Vec::new()),
        P::Invalid { field, .. } => ("invalid-field", None, Some(field.clone()), Vec::new()),
        P::InFile { origin, error } => {
            let (code, _, field, problems) = param_parts(error);
            (code, Some(origin.clone()), field, problems)
        }
    }
}

/// What an uncertainty-file error says, field by field.
fn uncertainty_parts(e: &uncertainty::UncertaintyError) -> (&'static str, Option<String>, Option<String>, Vec<String>) {
    use uncertainty::UncertaintyError as U;
    match e {
        U::File(p) => param_parts(p),
        _ => ("uncertainty", None, None, Vec::new()),
    }
}

/// The first `line N` a text names, if any.
fn line_in(text: &str) -> Option<u64> {
    let at = text.find("line ")?;
    text[at + 5..].split(|c: char| !c.is_ascii_digit()).next()?.parse().ok()
}

/// The error as the JSON object `--format json` prints.
pub fn describe(e: &anyhow::Error) -> Value {
    let mut parts = ("error", None, None, Vec::new());
    for cause in e.chain() {
        if let Some(p) = cause.downcast_ref::<params::ParamError>() {
            parts = param_parts(p);
            break;
        }
        if let Some(u) = cause.downcast_ref::<uncertainty::UncertaintyError>() {
            parts = uncertainty_parts(u);
            break;
        }
        if cause.downcast_ref::<std::io::Error>().is_some() {
            parts.0 = "io";
        }
    }
    let (code, file, field, problems) = parts;
    let message = format!("{e:#}");
    let line = problems.first().and_then(|p| line_in(p)).or_else(|| line_in(&message));
    // An option the message names first (`--duration-s ...`), for the
    // errors of a command's own checks.
    let option = message
        .split(|c: char| c.is_whitespace() || c == '`' || c == '=' || c == ':' || c == ',')
        .find(|w| w.starts_with("--") && w.len() > 2);
    json!({
        "error": {
            "code": code,
            "file": file,
            "field": field,
            "option": option,
            "line": line,
            "message": message,
            "problems": problems,
            "causes": e.chain().map(|c| c.to_string()).collect::<Vec<_>>(),
        }
    })
}

/// A command-line usage error (clap's) as the same object.
pub fn describe_usage(e: &clap::Error) -> Value {
    let message = e.to_string();
    json!({
        "error": {
            "code": "usage",
            "file": null,
            "field": null,
            "option": null,
            "line": null,
            "message": message.trim_end(),
            "problems": [],
            "causes": [],
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_layout_error_names_its_code_file_and_first_line() {
        let e = anyhow::Error::new(params::ParamError::Layout {
            origin: "frame.toml".into(),
            problems: vec!["line 7: frame.base_mass: missing (required)".into()],
        })
        .context("reading the frame");
        let v = describe(&e);
        assert_eq!(v["error"]["code"], "layout");
        assert_eq!(v["error"]["file"], "frame.toml");
        assert_eq!(v["error"]["line"], 7);
        assert_eq!(v["error"]["problems"][0], "line 7: frame.base_mass: missing (required)");
        let e = anyhow::Error::new(params::ParamError::InFile {
            origin: "bearing.toml".into(),
            error: Box::new(params::ParamError::Invalid { field: "bearing.theta".into(), reason: "80 deg".into() }),
        });
        let v = describe(&e);
        assert_eq!(
            (v["error"]["code"].as_str(), v["error"]["field"].as_str()),
            (Some("invalid-field"), Some("bearing.theta"))
        );
        assert_eq!(describe(&anyhow::anyhow!("something else"))["error"]["code"], "error");
    }
}
