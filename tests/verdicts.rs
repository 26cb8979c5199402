//! The committed verdicts say what each check is: none is left pending (a
//! pending check is work not done), and every number that nothing can
//! check (a context number) says why, in its own words.

use std::path::Path;

#[test]
fn no_check_is_pending_and_every_context_number_says_why() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("report/checks.json");
    let checks: Vec<serde_json::Value> = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert!(checks.len() > 200, "{} checks", checks.len());
    let verdict = |c: &serde_json::Value| c["verdict"].as_str().unwrap().to_string();
    let pending: Vec<&str> =
        checks.iter().filter(|c| verdict(c) == "pending").map(|c| c["id"].as_str().unwrap()).collect();
    assert!(pending.is_empty(), "pending: {pending:?}");
    let mut reasons = std::collections::BTreeSet::new();
    for c in checks.iter().filter(|c| verdict(c) == "context") {
        let reason = c["reason"].as_str().unwrap();
        assert!(reason.len() > 20, "{}: the reason `{reason}` says too little", c["id"]);
        assert!(!reason.contains("no input of ours determines this number"), "{}: a generic reason", c["id"]);
        reasons.insert(reason.to_string());
    }
    assert!(reasons.len() >= 8, "context reasons are the numbers' own, not one sentence for all: {reasons:?}");
}
