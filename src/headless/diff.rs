//! What changed between a snapshot and a run: a one-line summary of the state ("verdict HIT →
//! MISS; hit triangle 0 → none; β 0.25 → -0.1; camera moved"), then a unified diff of the
//! output limited to the changed regions. JSON outputs are compared number by number within
//! the snapshot's tolerance, and their diff shows only the numbers beyond it.

use serde_json::Value;

/// The state a summary compares, from a dump's full state ([`super::state_json`]): what a
/// test author looks at first. Kept in a text or ANSI snapshot's header.
pub fn summary_state(full: &Value) -> Value {
    serde_json::json!({
        "verdict": full["verdict"],
        "hit_triangle": full["closest"]["triangle"],
        "triangle": full["triangle"]["index"],
        "beta": full["system"]["beta"],
        "gamma": full["system"]["gamma"],
        "t": full["system"]["t"],
        "origin": full["ray"]["origin"],
        "direction": full["ray"]["direction"],
        "rules": full["rules"],
        "camera": [full["camera"]["eye"], full["camera"]["target"], full["camera"]["fov"]],
        "scene": full["scene"]["index"],
        "walkthrough": full["walkthrough"]["step"],
        "size": full["size"],
    })
}

/// The last JSON value of a `json` or `jsonl` output (its last dump), if it has one.
pub fn last_value(output: &str) -> Option<Value> {
    serde_json::Deserializer::from_str(output).into_iter::<Value>().map_while(Result::ok).last()
}

/// Every JSON value of an output, or `None` if it is not a stream of JSON values.
fn values(output: &str) -> Option<Vec<Value>> {
    serde_json::Deserializer::from_str(output).into_iter::<Value>().collect::<Result<_, _>>().ok()
}

/// Whether two numbers agree within `tol`, relative to the larger (absolute below 1): a
/// JSON snapshot's tolerance, and `check`'s.
pub fn close(a: f64, b: f64, tol: f64) -> bool {
    a == b || (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0)
}

/// `actual` with each number that agrees with `expected`'s (same place, within `tol`)
/// replaced by the expected one: what is left different is beyond the tolerance.
fn align(expected: &Value, actual: &Value, tol: f64) -> Value {
    match (expected, actual) {
        (Value::Number(e), Value::Number(a)) => match (e.as_f64(), a.as_f64()) {
            (Some(x), Some(y)) if close(x, y, tol) => expected.clone(),
            _ => actual.clone(),
        },
        (Value::Array(e), Value::Array(a)) if e.len() == a.len() => {
            Value::Array(e.iter().zip(a).map(|(e, a)| align(e, a, tol)).collect())
        }
        (Value::Object(e), Value::Object(a)) => Value::Object(
            a.iter()
                .map(|(k, v)| (k.clone(), e.get(k).map_or_else(|| v.clone(), |ev| align(ev, v, tol))))
                .collect(),
        ),
        _ => actual.clone(),
    }
}

/// `actual` as the snapshot would store it, its numbers within `tolerance` of the stored
/// ones replaced by those (`None` when either is not JSON, or the tolerance is 0): equal to the
/// stored output when everything agrees.
pub fn within_tolerance(expected: &str, actual: &str, jsonl: bool, tolerance: f64) -> Option<String> {
    if tolerance <= 0.0 {
        return None;
    }
    let (e, a) = (values(expected)?, values(actual)?);
    let aligned: Vec<Value> = a
        .iter()
        .enumerate()
        .map(|(i, v)| e.get(i).map_or_else(|| v.clone(), |ev| align(ev, v, tolerance)))
        .collect();
    let printed: Vec<String> = aligned
        .iter()
        .map(|v| if jsonl { crate::safe::json_compact(v) } else { crate::safe::json_pretty(v) } + "\n")
        .collect();
    Some(printed.concat())
}

/// The summary line: what differs between the two summary states, or that the state is the
/// same and only the drawing changed.
pub fn summary(expected: Option<&Value>, actual: &Value) -> String {
    let Some(expected) = expected else {
        return "summary: the snapshot stores no state (accept it once with --update to get one)".into();
    };
    let shown = |v: &Value| match v {
        Value::Null => "none".to_string(),
        Value::String(s) => crate::safe::safe(s).to_string(),
        Value::Number(n) => n.as_f64().map_or_else(|| n.to_string(), |x| x.to_string()),
        Value::Array(xs) if xs.iter().all(Value::is_number) => {
            let xs: Vec<String> = xs.iter().filter_map(Value::as_f64).map(|x| x.to_string()).collect();
            format!("({})", xs.join(", "))
        }
        other => other.to_string(),
    };
    // Each key of the summary state, how it is named, and whether only "moved" is said.
    const SAID: [(&str, &str, bool); 13] = [
        ("verdict", "verdict", false),
        ("hit_triangle", "hit triangle", false),
        ("triangle", "tested triangle", false),
        ("beta", "β", false),
        ("gamma", "γ", false),
        ("t", "t", false),
        ("origin", "r", false),
        ("direction", "d", false),
        ("rules", "rules", false),
        ("camera", "camera", true),
        ("scene", "scene", false),
        ("walkthrough", "walkthrough step", false),
        ("size", "size", false),
    ];
    let parts: Vec<String> = SAID
        .iter()
        .filter(|(key, ..)| expected[*key] != actual[*key])
        .map(|&(key, label, whole)| {
            if whole {
                format!("{label} moved")
            } else {
                format!("{label} {} → {}", shown(&expected[key]), shown(&actual[key]))
            }
        })
        .collect();
    if parts.is_empty() {
        "summary: the same state; only the drawing differs".into()
    } else {
        format!("summary: {}", parts.join("; "))
    }
}

/// A unified diff of two outputs, three lines of context around each change.
pub fn unified(expected: &str, actual: &str, name: &str) -> String {
    similar::TextDiff::from_lines(expected, actual)
        .unified_diff()
        .context_radius(3)
        .header(&format!("{name} (expected)"), "actual")
        .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_within_the_tolerance_agree() {
        let e = "{\n  \"a\": 1.0,\n  \"b\": [0.1, 2.0]\n}\n";
        let a = "{\n  \"a\": 1.0000000000000002,\n  \"b\": [0.1, 2.5]\n}\n";
        let aligned = within_tolerance(e, a, false, 1e-12).unwrap();
        let back: Value = serde_json::from_str(&aligned).unwrap();
        assert_eq!(back["a"], 1.0, "one ulp is within 1e-12");
        assert_eq!(back["b"][1], 2.5, "0.5 is not");
        assert!(within_tolerance(e, a, false, 0.0).is_none(), "0 is exact");
        assert!(close(1e-20, 0.0, 1e-12) && !close(1e-9, 0.0, 1e-12));
    }

    #[test]
    fn the_summary_names_what_changed() {
        let state = |hit: bool, beta: f64, eye: f64| {
            summary_state(&serde_json::json!({
                "verdict": if hit { "HIT" } else { "MISS" },
                "closest": if hit { serde_json::json!({"triangle": 12}) } else { Value::Null },
                "triangle": {"index": 12}, "system": {"beta": beta, "gamma": 0.5, "t": 1.0},
                "camera": {"eye": [0.0, 0.0, eye], "target": [0.0, 0.0, 0.0], "fov": 60.0},
            }))
        };
        assert_eq!(
            summary(Some(&state(true, 0.25, 10.0)), &state(false, -0.1, 9.0)),
            "summary: verdict HIT → MISS; hit triangle 12 → none; β 0.25 → -0.1; camera moved"
        );
        assert_eq!(
            summary(Some(&state(true, 0.25, 10.0)), &state(true, 0.25, 10.0)),
            "summary: the same state; only the drawing differs"
        );
    }
}
