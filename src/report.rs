//! What `trisect cast` reports about one ray, as text or JSON (SPEC §2). The same JSON shape
//! is what `trisect script --format json` prints at each dump.

use glam::DVec3;
use serde_json::{Value, json};

use crate::fmt::{json_num, json_vec, short, vec_short};
use crate::geom::Rules;
use crate::geom::system::{Failure, Singularity, StepOp};
use crate::geom::{Ray, Solution, Status, Step, system};
use crate::scene::{Hit, Scene, World};

/// The unknowns' names, by index.
pub const VARS: [&str; 3] = ["β", "γ", "t"];
/// The unknowns' JSON keys, by index.
pub const VAR_KEYS: [&str; 3] = ["beta", "gamma", "t"];

/// A ray, its closest hit and the system of the triangle it is about.
#[derive(Debug, Clone)]
pub struct CastReport {
    /// The ray as given.
    pub ray: Ray,
    /// Which hits count.
    pub rules: Rules,
    /// The scene's closest hit.
    pub closest: Option<Hit>,
    /// The triangle reported on (the closest hit, `--triangle N`, or the only triangle).
    pub focus: Option<usize>,
    /// Its system, solved with steps.
    pub solution: Option<Solution>,
    /// The focus triangle's node is hidden in the viewer: the ray passes through it, so
    /// whatever its system says it is not hit.
    pub hidden: bool,
}

impl CastReport {
    /// Casts `ray` and solves the focus triangle's system. `triangle` forces the focus; by
    /// default it is the closest hit, or on a miss the scene's only triangle if it has one.
    pub fn new(world: &World, ray: Ray, triangle: Option<usize>, rules: Rules) -> CastReport {
        let scene = world.scene();
        let closest = world.closest_hit(&ray, rules, None);
        let focus = triangle.or(closest.map(|h| h.triangle)).or((scene.len() == 1).then_some(0));
        let solution = focus.map(|i| system::solve(&scene.triangle(i), &ray));
        CastReport { ray, rules, closest, focus, solution, hidden: false }
    }

    /// The focus triangle is hit under the rules.
    pub fn hit(&self) -> bool {
        !self.hidden && self.solution.as_ref().is_some_and(|s| s.hit(self.rules.assignment))
    }

    /// The JSON object of SPEC §2.
    pub fn to_json(&self, scene: &Scene) -> Value {
        let triangle = self.focus.map(|i| triangle_json(scene, i)).unwrap_or(Value::Null);
        let (system, conditions, point, steps, verdict) = match &self.solution {
            Some(s) => (
                system_json(s),
                conditions_json(s),
                self.focus
                    .and_then(|f| points(scene, f, s, &self.ray))
                    .map(|(p, q)| (json_vec(p), json_vec(q)))
                    .unwrap_or((Value::Null, Value::Null)),
                Value::Array(s.steps.iter().map(step_json).collect()),
                Value::String(self.verdict(s)),
            ),
            None => (
                Value::Null,
                Value::Null,
                (Value::Null, Value::Null),
                Value::Array(vec![]),
                Value::String("MISS — the ray hits no triangle".into()),
            ),
        };
        let (point, point_barycentric) = point;
        let occluded_by = self.occluded_by().map(Value::from).unwrap_or(Value::Null);
        json!({
            "version": crate::fmt::JSON_VERSION,
            "ray": {"origin": json_vec(self.ray.origin), "direction": json_vec(self.ray.dir)},
            "rules": if self.rules.assignment { "assignment" } else { "standard" },
            "hit": self.hit(),
            "focus_hidden": self.hidden,
            "triangle": triangle,
            "system": system,
            "conditions": conditions,
            "point": point,
            "point_barycentric": point_barycentric,
            "closest": self.closest.map(hit_json).unwrap_or(Value::Null),
            "occluded_by": occluded_by,
            "verdict": verdict,
            "steps": steps,
        })
    }

    /// The closest hit, when the focus triangle is hit too but lies behind it.
    pub fn occluded_by(&self) -> Option<usize> {
        match (self.closest, self.focus) {
            (Some(h), Some(f)) if h.triangle != f && self.hit() => Some(h.triangle),
            _ => None,
        }
    }

    /// [`verdict_line`], or why a hidden triangle is not hit.
    pub fn verdict(&self, s: &Solution) -> String {
        if self.hidden {
            "MISS — the triangle's node is hidden: the ray passes through it".into()
        } else {
            verdict_line(s, self.rules)
        }
    }

    /// The human-readable report.
    pub fn to_text(&self, scene: &Scene) -> String {
        let mut out = String::new();
        let push = |out: &mut String, s: String| {
            out.push_str(&s);
            out.push('\n');
        };
        push(
            &mut out,
            format!("ray        r = {}  d = {}", vec_short(self.ray.origin), vec_short(self.ray.dir)),
        );
        if self.rules.assignment {
            push(&mut out, "rules      assignment (t ≥ 0 ignored)".into());
        }
        match self.closest {
            Some(h) => push(
                &mut out,
                format!(
                    "closest    triangle {} at t = {} (distance {})",
                    h.triangle,
                    short(h.t),
                    short(h.t.abs() * self.ray.dir.length())
                ),
            ),
            None => push(&mut out, "closest    none: the ray hits no triangle".into()),
        }
        let (Some(f), Some(s)) = (self.focus, &self.solution) else {
            push(&mut out, "result     MISS".into());
            return out;
        };
        push(&mut out, format!("result     {}", self.verdict(s)));
        if let Some(k) = self.occluded_by() {
            push(&mut out, format!("in front   triangle {k}, the closest hit, hides this one"));
        }
        push(&mut out, format!("triangle   {}", origin_line(scene, f)));
        let t = scene.triangle(f);
        for (name, v) in [("a", t.a), ("b", t.b), ("c", t.c)] {
            push(&mut out, format!("           {name} = {}", vec_short(v)));
        }
        push(&mut out, "system     A·x = b with A = [a−b | a−c | d], b = a − r, x = [β, γ, t]".into());
        for line in system_lines(s) {
            push(&mut out, format!("           {line}"));
        }
        push(&mut out, format!("det A      {}  (relative {})", short(s.det), short(s.det_relative)));
        match s.status {
            Status::Singular(why) => {
                push(&mut out, format!("singular   {}", why.explain()));
            }
            Status::Grazing { digits_lost } => {
                push(
                    &mut out,
                    format!("grazing    ill-conditioned: about {digits_lost:.1} of 16 digits lost"),
                );
            }
            Status::Regular => {}
        }
        if let (Some(x), Some(c)) = (s.x, s.conditions) {
            push(
                &mut out,
                format!(
                    "solution   β = {}  γ = {}  t = {}  α = 1 − β − γ = {}",
                    short(x[0]),
                    short(x[1]),
                    short(x[2]),
                    short(1.0 - x[0] - x[1])
                ),
            );
            push(&mut out, "conditions".into());
            let rows = [
                ("β ≥ 0", c.beta, Failure::Beta),
                ("γ ≥ 0", c.gamma, Failure::Gamma),
                ("β + γ ≤ 1", c.sum, Failure::Sum),
                ("t ≥ 0", c.t, Failure::T),
            ];
            for (label, cond, failure) in rows {
                let ignored = failure == Failure::T && self.rules.assignment;
                // An unplaceable point fails as a whole; each condition is still shown as
                // what it is: settled beyond its error bound either way, or not known.
                let mark = match cond.known() {
                    Some(true) => "✓",
                    Some(false) => "✗",
                    None => "?",
                };
                let note = if !cond.holds && failure != Failure::T && c.unplaceable() {
                    let known = match cond.settled() {
                        Some(_) => "settled beyond its error bound",
                        None => "not known: within its error bound of the edge",
                    };
                    format!(
                        "  {known}; the point is unplaceable: β and γ are known only to within {} (more than {} of the triangle)",
                        short(c.placement_error()),
                        short(crate::geom::system::PLACEABLE_BOUND)
                    )
                } else if !cond.holds {
                    format!("  {}: {}", failure.inequality(), failure.meaning())
                } else if cond.holds_by_tolerance() {
                    format!("  (within rounding tolerance {})", short(cond.tolerance))
                } else {
                    String::new()
                };
                let ignored = if ignored { "  (ignored under assignment rules)" } else { "" };
                push(&mut out, format!("  {label:<10} {:>24}  {mark}{note}{ignored}", short(cond.value)));
            }
            let p1 = self.ray.at(x[2]);
            let p2 = t.point(x[0], x[1]);
            push(&mut out, format!("point      r + t·d = {}", vec_short(p1)));
            push(&mut out, format!("           a + β(b−a) + γ(c−a) = {}", vec_short(p2)));
            push(&mut out, format!("distance   t·|d| = {}", short(x[2] * self.ray.dir.length())));
        }
        if let Some(r) = s.residual {
            push(&mut out, format!("residual   ‖A·x − b‖ = {}", short(r)));
        }
        push(&mut out, "steps      Gaussian elimination with partial pivoting on [A | b]".into());
        for (i, st) in s.steps.iter().enumerate() {
            push(&mut out, format!("  {:>2}. {}", i + 1, describe_step(st)));
        }
        out
    }
}

/// One line saying HIT or MISS and why.
pub fn verdict_line(s: &Solution, rules: Rules) -> String {
    match (s.status, s.conditions) {
        (Status::Singular(why), _) => format!("MISS — singular system: {}", why.explain()),
        (_, Some(c)) => match c.first_failure(rules.assignment) {
            None if rules.assignment && !c.t.holds => {
                "HIT under assignment rules — but t < 0: the triangle is behind the ray's origin".to_string()
            }
            None => "HIT".to_string(),
            Some(f) => format!("MISS — {}: {}", f.inequality(), f.meaning()),
        },
        (_, None) => "MISS".to_string(),
    }
}

/// `3  node 0 "triangle" · mesh 0 "assignment_triangle" · primitive 0 · local 0`.
pub fn origin_line(scene: &Scene, i: usize) -> String {
    let o = scene.origin(i);
    let node = scene.document.nodes.get(o.node).and_then(|n| n.name.clone());
    let mesh = scene.document.meshes.get(o.mesh).and_then(|m| m.name.clone());
    let q = |n: Option<String>| n.map(|n| format!(" \"{}\"", crate::safe::safe(&n))).unwrap_or_default();
    let instance = o.instance.map(|k| format!(" · instance {k}")).unwrap_or_default();
    format!(
        "{i}  node {}{}{instance} · mesh {}{} · primitive {} · local {}",
        o.node,
        q(node),
        o.mesh,
        q(mesh),
        o.primitive,
        o.local
    )
}

/// The system `[A | b]` as aligned text lines with the column labels.
pub fn system_lines(s: &Solution) -> Vec<String> {
    let a = &s.system.a;
    let cells: Vec<Vec<String>> =
        (0..3).map(|i| (0..3).map(|j| short(a[i][j])).chain([short(s.system.b[i])]).collect()).collect();
    let labels = ["a−b", "a−c", "d", "a−r"];
    let width: Vec<usize> = (0..4)
        .map(|j| {
            cells.iter().map(|r| r[j].chars().count()).chain([labels[j].chars().count()]).max().unwrap_or(1)
        })
        .collect();
    let pad = |s: &str, w: usize| format!("{}{s}", " ".repeat(w.saturating_sub(s.chars().count())));
    let mut out = vec![format!(
        "  {}   {}    {}",
        (0..3).map(|j| pad(labels[j], width[j])).collect::<Vec<_>>().join("  "),
        "   ",
        pad(labels[3], width[3])
    )];
    let brackets = [("┌", "┐"), ("│", "│"), ("└", "┘")];
    let xs = ["β", "γ", "t"];
    for i in 0..3 {
        let (l, r) = brackets[i];
        let eq = if i == 1 { "=" } else { " " };
        out.push(format!(
            "{l} {} {r} {l}{}{r} {eq} {l} {} {r}",
            (0..3).map(|j| pad(&cells[i][j], width[j])).collect::<Vec<_>>().join("  "),
            xs[i],
            pad(&cells[i][3], width[3])
        ));
    }
    out
}

/// A sentence for one elimination step.
pub fn describe_step(st: &Step) -> String {
    let label = |pos: usize| format!("R{}", st.labels[pos] + 1);
    match st.op {
        StepOp::Pivot { col, row, value, .. } => format!(
            "pivot for column {}: {} ({}) has the largest |entry| at or below the diagonal",
            col + 1,
            label(row),
            short(value)
        ),
        StepOp::Swap { i, j, .. } => {
            format!("swap rows {} and {}: {} moves up, {} moves down", i + 1, j + 1, label(i), label(j))
        }
        StepOp::Eliminate { col, target, pivot_row, multiplier } => format!(
            "{t} ← {t} − ({m})·{p}   clears column {c} of {t}",
            t = label(target),
            m = short(multiplier),
            p = label(pivot_row),
            c = col + 1
        ),
        StepOp::BackSubstitute { var, numerator, pivot, value, .. } => {
            format!("{} = {} / {} = {}", VARS[var], short(numerator), short(pivot), short(value))
        }
        StepOp::Stop { col, value, threshold } => format!(
            "stop: the best pivot of column {} is {} (|pivot| ≤ {}): A is singular to working precision",
            col + 1,
            short(value),
            short(threshold)
        ),
    }
}

/// `{"index":…, "node":…, "mesh":…, "primitive":…, "instance":…, "local":…, "vertices":[…]}`
/// plus names; `instance` is the GPU instance (`EXT_mesh_gpu_instancing`), else null.
pub fn triangle_json(scene: &Scene, i: usize) -> Value {
    let o = scene.origin(i);
    let t = scene.triangle(i);
    json!({
        "index": i,
        "node": o.node,
        "mesh": o.mesh,
        "primitive": o.primitive,
        "instance": o.instance,
        "local": o.local,
        "node_name": scene.document.nodes.get(o.node).and_then(|n| n.name.clone()),
        "mesh_name": scene.document.meshes.get(o.mesh).and_then(|m| m.name.clone()),
        "vertices": [json_vec(t.a), json_vec(t.b), json_vec(t.c)],
    })
}

/// The `"system"` object.
pub fn system_json(s: &Solution) -> Value {
    let a = &s.system.a;
    let rows: Vec<Value> = a.iter().map(|r| Value::Array(r.iter().map(|v| json_num(*v)).collect())).collect();
    let (status, reason, digits) = match s.status {
        Status::Regular => ("regular", Value::Null, Value::Null),
        Status::Grazing { digits_lost } => ("grazing", Value::Null, json_num(digits_lost)),
        Status::Singular(why) => ("singular", Value::String(singular_key(why).into()), Value::Null),
    };
    let x = s.x.map(|x| x.map(json_num));
    // κ∞ of A with unit columns; for a singular system the estimate the walkthrough shows
    // beside its stop (null only when that is infinite).
    let k =
        if s.condition.is_finite() { s.condition } else { crate::geom::system::condition_number(&s.system) };
    let condition = if k.is_finite() { json_num(k) } else { Value::Null };
    json!({
        "A": rows,
        "b": s.system.b.iter().map(|v| json_num(*v)).collect::<Vec<_>>(),
        "det": json_num(s.det),
        "det_relative": json_num(s.det_relative),
        "beta": x.as_ref().map(|x| x[0].clone()).unwrap_or(Value::Null),
        "gamma": x.as_ref().map(|x| x[1].clone()).unwrap_or(Value::Null),
        "t": x.as_ref().map(|x| x[2].clone()).unwrap_or(Value::Null),
        "alpha": s.x.map(|x| json_num(1.0 - x[0] - x[1])).unwrap_or(Value::Null),
        "singular": matches!(s.status, Status::Singular(_)),
        "status": status,
        "reason": reason,
        "digits_lost": digits,
        "condition": condition,
        "residual": s.residual.map(json_num).unwrap_or(Value::Null),
    })
}

fn singular_key(s: Singularity) -> &'static str {
    match s {
        Singularity::DegenerateTriangle => "degenerate_triangle",
        Singularity::ParallelRay => "parallel_ray",
        Singularity::RayInPlane => "ray_in_plane",
    }
}

/// The `"conditions"` object: each condition's truth value, plus their values.
pub fn conditions_json(s: &Solution) -> Value {
    match s.conditions {
        None => Value::Null,
        Some(c) => json!({
            "beta": c.beta.holds,
            "gamma": c.gamma.holds,
            "sum": c.sum.holds,
            "t": c.t.holds,
            "values": {"beta": json_num(c.beta.value), "gamma": json_num(c.gamma.value),
                       "sum": json_num(c.sum.value), "t": json_num(c.t.value)},
            "tolerances": {"beta": json_num(c.beta.tolerance), "gamma": json_num(c.gamma.tolerance),
                           "sum": json_num(c.sum.tolerance), "t": json_num(c.t.tolerance)},
            "failed": c.first_failure(false).map(|f| f.key()),
        }),
    }
}

/// Both forms of the hit point, `r + t·d` and `a + β(b−a) + γ(c−a)`.
pub fn points(scene: &Scene, focus: usize, s: &Solution, ray: &Ray) -> Option<(DVec3, DVec3)> {
    let x = s.x?;
    Some((ray.at(x[2]), scene.triangle(focus).point(x[0], x[1])))
}

/// A closest hit as JSON.
pub fn hit_json(h: Hit) -> Value {
    json!({"triangle": h.triangle, "t": json_num(h.t), "beta": json_num(h.beta), "gamma": json_num(h.gamma)})
}

/// One step as JSON: `{"op": "pivot"|"swap"|"eliminate"|"back_substitute"|"stop", …}` with
/// the augmented matrix after it and the row labels (1-based: 1 = R1).
pub fn step_json(st: &Step) -> Value {
    let matrix: Vec<Value> =
        st.matrix.iter().map(|r| Value::Array(r.iter().map(|v| json_num(*v)).collect())).collect();
    let labels: Vec<usize> = st.labels.iter().map(|l| l + 1).collect();
    let mut v = match st.op {
        StepOp::Pivot { col, row, label, value } => {
            json!({"op": "pivot", "column": col, "row": row, "label": label + 1, "value": json_num(value)})
        }
        StepOp::Swap { col, i, j } => json!({"op": "swap", "column": col, "rows": [i, j]}),
        StepOp::Eliminate { col, target, pivot_row, multiplier } => json!({
            "op": "eliminate", "column": col, "target": target, "pivot_row": pivot_row,
            "multiplier": json_num(multiplier),
        }),
        StepOp::BackSubstitute { var, row, numerator, pivot, value } => json!({
            "op": "back_substitute", "variable": VAR_KEYS[var], "row": row,
            "numerator": json_num(numerator), "pivot": json_num(pivot), "value": json_num(value),
        }),
        StepOp::Stop { col, value, threshold } => {
            json!({"op": "stop", "column": col, "value": json_num(value), "threshold": json_num(threshold)})
        }
    };
    v["matrix"] = Value::Array(matrix);
    v["labels"] = json!(labels);
    v["text"] = Value::String(describe_step(st));
    v
}
