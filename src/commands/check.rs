//! `trisect check ANSWERS [SCENE]`: an answer checker (an autograder). A student's results —
//! what their own solver printed for each ray: β, γ, t and hit — are compared with trisect's,
//! within a tolerance; every wrong answer gets a line, the first one the command whose
//! walkthrough explains it, and a wrong answer is exit 1.
//!
//! Answers are CSV with a header (columns by name: `ox,oy,oz,dx,dy,dz` for the ray, then any
//! of `beta`, `gamma`, `t`, `hit`; others are ignored) or JSON Lines (`{"origin": [..],
//! "direction": [..], "beta": .., "gamma": .., "t": .., "hit": ..}`). A value left out (an
//! empty cell, a missing key, `null`) is not checked; `nan` (or `inf`) says "no single
//! solution", right exactly when the system is singular. Without rays in the answers, the
//! rays come from `--rays FILE`, line by line.

use glam::DVec3;

use super::Context;
use crate::error::{Error, Result};
use crate::geom::Ray;
use crate::report::CastReport;
use crate::safe::safe;
use crate::scene::bvh::Rules;

/// `trisect check`.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// The answers: CSV with a header, or JSON Lines ('-' reads standard input).
    pub answers: String,
    /// The scene the answers are about (default @assignment).
    pub scene: Option<String>,
    /// The rays, one a line (`ox oy oz dx dy dz`), when the answers do not give them.
    #[arg(long, value_name = "FILE")]
    pub rays: Option<String>,
    /// How far an answer may be from trisect's: relative to the larger, absolute below 1.
    #[arg(long, value_name = "TOL", default_value_t = 1e-9, value_parser = crate::headless::snapshot::parse_tolerance)]
    pub tolerance: f64,
    /// Ignore t ≥ 0, as the assignment did: a hit is β ≥ 0, γ ≥ 0, β + γ ≤ 1.
    #[arg(long)]
    pub assignment_rules: bool,
    /// β, γ and t are about this triangle (global index), not the closest hit (or, on a miss,
    /// the scene's only triangle).
    #[arg(long, value_name = "N")]
    pub triangle: Option<usize>,
}

/// One answer: where it is in the file, its ray (if the file gives it), what it says.
#[derive(Debug, Clone, PartialEq)]
pub struct Answer {
    /// The line of the file.
    pub line: usize,
    /// The ray, when the answers give it.
    pub ray: Option<(DVec3, DVec3)>,
    /// β, γ and t, each when given (NaN: "no single solution").
    pub x: [Option<f64>; 3],
    /// The verdict, when given.
    pub hit: Option<bool>,
}

/// Runs `check`.
pub fn run(args: CheckArgs, ctx: &Context) -> Result<()> {
    let scene_name = args.scene.clone().unwrap_or_else(|| "@assignment".into());
    if args.answers == "-" && (args.rays.as_deref() == Some("-") || scene_name == "-") {
        return Err(Error::Usage(
            "check: only one of the answers, the rays and the scene can be stdin (-)".into(),
        ));
    }
    let text = super::read_text(&args.answers)?;
    let name = if args.answers == "-" { "stdin".to_string() } else { args.answers.clone() };
    let answers = parse_answers(&text, &name)?;
    let given_rays = answers.iter().filter(|a| a.ray.is_some()).count();
    let rays: Vec<Ray> = match (&args.rays, given_rays) {
        (Some(_), n) if n > 0 => {
            return Err(Error::Usage(format!("check: {} gives its own rays; drop --rays", safe(&name))));
        }
        (Some(file), _) => {
            let rays = crate::batch::parse_rays(&super::read_text(file)?, file)?;
            if rays.len() != answers.len() {
                return Err(Error::BadInput {
                    location: safe(&name).to_string(),
                    message: format!("{} answers for {} rays in {}", answers.len(), rays.len(), safe(file)),
                });
            }
            rays
        }
        (None, n) if n == answers.len() => answers
            .iter()
            .map(|a| {
                let (o, d) = a.ray.expect("every answer has its ray");
                Ray::new(o, d).map_err(|e| Error::BadInput {
                    location: format!("{}:{}", safe(&name), a.line),
                    message: format!("the ray: {e}"),
                })
            })
            .collect::<Result<_>>()?,
        (None, _) => {
            return Err(Error::Usage(format!(
                "check: {} does not give every ray (columns ox,oy,oz,dx,dy,dz, or origin and direction): give --rays FILE",
                safe(&name)
            )));
        }
    };
    let (world, _) = super::open_with_progress(&scene_name, ctx)?;
    if let Some(t) = args.triangle
        && t >= world.scene().len()
    {
        return Err(Error::Usage(format!(
            "--triangle {t}: the scene has {}",
            crate::fmt::count(world.scene().len(), "triangle", "triangles")
        )));
    }
    let rules = Rules { assignment: args.assignment_rules };
    let mut out = String::new();
    let mut first_wrong = None;
    let mut wrong = 0;
    for (a, ray) in answers.iter().zip(&rays) {
        let report = CastReport::new(&world, *ray, args.triangle, rules);
        let faults = compare(a, &report, world.scene(), args.tolerance);
        if faults.is_empty() {
            continue;
        }
        wrong += 1;
        first_wrong.get_or_insert(*ray);
        out += &format!(
            "wrong   line {}: r {}, d {}: {}\n",
            a.line,
            crate::fmt::vec_short(ray.origin),
            crate::fmt::vec_short(ray.dir),
            faults.join("; ")
        );
    }
    out += &format!(
        "checked {}: {} right, {wrong} wrong (tolerance {:e}{})\n",
        crate::fmt::count(answers.len(), "answer", "answers"),
        answers.len() - wrong,
        args.tolerance,
        if rules.assignment { ", assignment rules" } else { ", t ≥ 0 required" }
    );
    if let Some(ray) = first_wrong {
        let coords = |v: DVec3| format!("{},{},{}", v.x, v.y, v.z);
        out += &format!(
            "explained step by step: trisect cast {} --origin {} --dir {}{}{} --format markdown\n  or in the viewer: trisect {}, then :ray {} {} and w\n",
            safe(&scene_name),
            coords(ray.origin),
            coords(ray.dir),
            if rules.assignment { " --assignment-rules" } else { "" },
            args.triangle.map(|t| format!(" --triangle {t}")).unwrap_or_default(),
            safe(&scene_name),
            coords(ray.origin),
            coords(ray.dir)
        );
    }
    super::print(&out)?;
    if wrong > 0 {
        return Err(Error::CheckFailed(format!(
            "{} of {} wrong",
            wrong,
            crate::fmt::count(answers.len(), "answer", "answers")
        )));
    }
    Ok(())
}

/// What is wrong with an answer, one phrase per value (empty when it is right).
pub fn compare(a: &Answer, report: &CastReport, scene: &crate::scene::Scene, tol: f64) -> Vec<String> {
    let mut faults = Vec::new();
    let x = report.solution.as_ref().and_then(|s| s.x);
    let names = ["β", "γ", "t"];
    for k in 0..3 {
        let Some(given) = a.x[k] else { continue };
        match (x, given.is_finite()) {
            (Some(x), true) if crate::headless::diff::close(x[k], given, tol) => {}
            (Some(x), true) => faults.push(format!(
                "{} is {}, the answer says {given} (off by {:.3e})",
                names[k],
                x[k],
                (x[k] - given).abs()
            )),
            (Some(x), false) => faults.push(format!("{} is {}, the answer says {given}", names[k], x[k])),
            (None, false) => {}
            (None, true) => faults.push(format!(
                "{} has no single value (the system is singular, or there is no triangle), the answer says {given}",
                names[k]
            )),
        }
    }
    if let Some(hit) = a.hit {
        let truth = report.closest.is_some();
        if hit != truth {
            let verdict = report.to_json(scene)["verdict"].as_str().unwrap_or_default().to_string();
            faults.push(format!(
                "the verdict is {}, the answer says {}",
                safe(&verdict),
                if hit { "HIT" } else { "MISS" }
            ));
        }
    }
    faults
}

/// Parses answers: JSON Lines when the first thing in the file is `{`, else CSV with a header.
pub fn parse_answers(text: &str, name: &str) -> Result<Vec<Answer>> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let at = |line: usize, message: String| Error::BadInput {
        location: format!("{}:{line}", safe(name)),
        message,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let Some((first_line, first)) = lines.next() else {
        return Err(at(1, "no answers: the file is empty".into()));
    };
    let mut out = Vec::new();
    if first.starts_with('{') {
        for (n, line) in std::iter::once((first_line, first)).chain(lines) {
            let v: serde_json::Value =
                serde_json::from_str(line).map_err(|e| at(n, format!("not a JSON object: {e}")))?;
            let num = |key: &str| -> Result<Option<f64>> {
                match &v[key] {
                    serde_json::Value::Null => Ok(None),
                    serde_json::Value::Number(x) => Ok(x.as_f64()),
                    serde_json::Value::String(s) => number(s).map_err(|e| at(n, format!("{key}: {e}"))),
                    other => {
                        Err(at(n, format!("{key}: expected a number, got {}", safe(&other.to_string()))))
                    }
                }
            };
            let vec3 = |key: &str| -> Result<Option<DVec3>> {
                match &v[key] {
                    serde_json::Value::Null => Ok(None),
                    serde_json::Value::Array(xs) if xs.len() == 3 && xs.iter().all(|x| x.is_number()) => {
                        let c: Vec<f64> = xs.iter().filter_map(|x| x.as_f64()).collect();
                        Ok(Some(DVec3::new(c[0], c[1], c[2])))
                    }
                    _ => Err(at(n, format!("{key}: expected three numbers, [x, y, z]"))),
                }
            };
            let dir = match vec3("direction")? {
                Some(d) => Some(d),
                None => vec3("dir")?,
            };
            let ray = match (vec3("origin")?, dir) {
                (Some(o), Some(d)) => Some((o, d)),
                (None, None) => None,
                _ => return Err(at(n, "give both origin and direction, or neither".into())),
            };
            let hit = match &v["hit"] {
                serde_json::Value::Null => None,
                serde_json::Value::Bool(b) => Some(*b),
                serde_json::Value::String(s) => Some(verdict(s).map_err(|e| at(n, e))?),
                serde_json::Value::Number(x) => Some(verdict(&x.to_string()).map_err(|e| at(n, e))?),
                _ => return Err(at(n, "hit: expected true or false".into())),
            };
            out.push(Answer { line: n, ray, x: [num("beta")?, num("gamma")?, num("t")?], hit });
        }
        return Ok(out);
    }
    // CSV: the header names the columns.
    let header: Vec<String> = split_csv(first).iter().map(|h| h.trim().to_lowercase()).collect();
    let col = |names: &[&str]| header.iter().position(|h| names.contains(&h.as_str()));
    let ray_cols = ["ox", "oy", "oz", "dx", "dy", "dz"].map(|c| col(&[c]));
    let cols = [col(&["beta", "β"]), col(&["gamma", "γ"]), col(&["t"])];
    let hit_col = col(&["hit", "verdict"]);
    if cols.iter().all(Option::is_none) && hit_col.is_none() {
        return Err(at(
            first_line,
            "the header names none of beta, gamma, t, hit (CSV answers start with a header line, e.g. ox,oy,oz,dx,dy,dz,beta,gamma,t,hit)".into(),
        ));
    }
    let has_ray = ray_cols.iter().all(Option::is_some);
    if !has_ray && ray_cols.iter().any(Option::is_some) {
        return Err(at(first_line, "the header has some of ox,oy,oz,dx,dy,dz but not all six".into()));
    }
    for (n, line) in lines {
        let cells = split_csv(line);
        let cell =
            |c: Option<usize>| c.and_then(|c| cells.get(c)).map(|s| s.trim()).filter(|s| !s.is_empty());
        let value = |c: Option<usize>, what: &str| -> Result<Option<f64>> {
            match cell(c) {
                None => Ok(None),
                Some(s) => number(s).map_err(|e| at(n, format!("{what}: {e}"))),
            }
        };
        let ray = if has_ray {
            let v: Vec<f64> = ray_cols
                .iter()
                .zip(["ox", "oy", "oz", "dx", "dy", "dz"])
                .map(|(c, what)| value(*c, what)?.ok_or_else(|| at(n, format!("{what} is empty"))))
                .collect::<Result<_>>()?;
            Some((DVec3::new(v[0], v[1], v[2]), DVec3::new(v[3], v[4], v[5])))
        } else {
            None
        };
        let hit = cell(hit_col).map(|s| verdict(s).map_err(|e| at(n, e))).transpose()?;
        out.push(Answer {
            line: n,
            ray,
            x: [value(cols[0], "beta")?, value(cols[1], "gamma")?, value(cols[2], "t")?],
            hit,
        });
    }
    if out.is_empty() {
        return Err(at(first_line, "a header and no answers".into()));
    }
    Ok(out)
}

/// A number, or `nan`/`inf` (Python's and numpy's spellings too).
fn number(s: &str) -> std::result::Result<Option<f64>, String> {
    let t = s.trim().trim_matches('"');
    match t.to_lowercase().as_str() {
        "" | "none" | "null" | "-" => Ok(None),
        "nan" | "+nan" | "-nan" => Ok(Some(f64::NAN)),
        "inf" | "+inf" | "infinity" => Ok(Some(f64::INFINITY)),
        "-inf" | "-infinity" => Ok(Some(f64::NEG_INFINITY)),
        _ => t.parse::<f64>().map(Some).map_err(|_| format!("'{}' is not a number", safe(t))),
    }
}

/// A verdict: true/false, 1/0, hit/miss, yes/no (any case).
fn verdict(s: &str) -> std::result::Result<bool, String> {
    match s.trim().trim_matches('"').to_lowercase().as_str() {
        "true" | "1" | "hit" | "yes" | "y" | "t" => Ok(true),
        "false" | "0" | "miss" | "no" | "n" | "f" => Ok(false),
        other => Err(format!("hit: '{}' is not a verdict (true/false, 1/0, hit/miss)", safe(other))),
    }
}

/// The cells of a CSV line (commas; double quotes around a cell are allowed).
fn split_csv(line: &str) -> Vec<String> {
    let mut cells = vec![String::new()];
    let mut quoted = false;
    for c in line.chars() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => cells.push(String::new()),
            c => cells.last_mut().expect("one cell at least").push(c),
        }
    }
    cells
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn answers_parse_from_csv_and_json_lines() {
        let csv = "ox,oy,oz,dx,dy,dz,beta,gamma,t,hit\n0,-3,2,4,4,1,0.125,-1.25,-1,false\n# a comment\n0,0,5,0,0,-1,,0.5,nan,HIT\n";
        let a = parse_answers(csv, "a.csv").unwrap();
        assert_eq!(a.len(), 2);
        assert_eq!(a[0].ray, Some((DVec3::new(0.0, -3.0, 2.0), DVec3::new(4.0, 4.0, 1.0))));
        assert_eq!((a[0].x[0], a[0].hit), (Some(0.125), Some(false)));
        assert_eq!((a[1].line, a[1].x[0], a[1].hit), (4, None, Some(true)));
        assert!(a[1].x[2].unwrap().is_nan());
        let jsonl = "{\"origin\": [0, -3, 2], \"direction\": [4, 4, 1], \"beta\": 0.125, \"hit\": false}\n{\"beta\": null, \"gamma\": \"0.5\"}\n";
        let e = parse_answers(jsonl, "a.jsonl").unwrap();
        assert_eq!((e[0].x[0], e[0].hit, e[1].ray, e[1].x[1]), (Some(0.125), Some(false), None, Some(0.5)));
        for (bad, want) in [
            ("beta,gamma\n0.1,zz\n", "a.csv:2: gamma: 'zz' is not a number"),
            ("ox,oy,beta\n1,2,3\n", "a.csv:1: the header has some of ox,oy,oz,dx,dy,dz but not all six"),
            ("x,y\n1,2\n", "a.csv:1: the header names none of beta"),
            ("{\"origin\": [1, 2]}\n", "a.csv:1: origin: expected three numbers"),
            ("hit\nmaybe\n", "a.csv:2: hit: 'maybe' is not a verdict"),
            ("", "a.csv:1: no answers"),
        ] {
            let e = parse_answers(bad, "a.csv").unwrap_err().to_string();
            assert!(e.contains(want), "{bad:?}: {e}");
        }
    }
}
