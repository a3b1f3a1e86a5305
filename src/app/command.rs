//! The `:` command line: text → actions, with clear errors. Every setting reachable by a key
//! is reachable here too, with exact values.

use glam::DVec3;

use super::action::Action;

/// What a command asks for.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// Apply these actions in order.
    Actions(Vec<Action>),
    /// Focus a triangle by origin (node/mesh/primitive/local), resolved against the scene.
    TriangleByOrigin([usize; 4]),
    /// Set a boolean setting (None = toggle).
    Set(Setting, Option<bool>),
    /// Select a render mode or colour depth by name.
    Mode(String),
    /// Select a colour depth by name.
    Color(String),
    /// Export the walkthrough to a file (`!` = overwrite).
    Export { path: String, force: bool },
}

/// On/off settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Setting {
    /// Assignment rules (true = t ≥ 0 ignored).
    AssignmentRules,
    /// The animation.
    Animation,
    /// Coarse steps.
    Coarse,
    /// The grid.
    Grid,
    /// The panel.
    Panel,
    /// View along the ray.
    ViewAlongRay,
    /// The walkthrough.
    Walkthrough,
    /// Exact fractions in the walkthrough.
    Fractions,
    /// The scene panel (node tree).
    ScenePanel,
    /// Cramer's rule instead of elimination in the walkthrough.
    Cramer,
}

fn vec3(s: &str, what: &str) -> Result<DVec3, String> {
    crate::geom::parse_vec3(s, what)
}

fn index(s: &str, what: &str) -> Result<usize, String> {
    s.parse::<usize>().map_err(|_| format!(":{what} {s}: expected a whole number"))
}

/// An optional node number: none (the selected node) or one number.
fn node_arg(args: &[&str], what: &str) -> Result<Option<usize>, String> {
    match args {
        [] => Ok(None),
        [n] => index(n, what).map(Some),
        _ => Err(format!(":{what} takes a node number, or none for the selected node")),
    }
}

fn on_off(arg: Option<&str>, what: &str) -> Result<Option<bool>, String> {
    match arg {
        None => Ok(None),
        Some("on" | "true" | "yes" | "1") => Ok(Some(true)),
        Some("off" | "false" | "no" | "0") => Ok(Some(false)),
        Some(other) => Err(format!(":{what} {other}: expected on or off")),
    }
}

/// Parses one command line (without the leading ':').
pub fn parse(line: &str) -> Result<Command, String> {
    let line = line.trim();
    let (name, rest) = match line.split_once(char::is_whitespace) {
        Some((n, r)) => (n, r.trim()),
        None => (line, ""),
    };
    let args: Vec<&str> = rest.split_whitespace().collect();
    let one = |what: &str| -> Result<&str, String> {
        match args.as_slice() {
            [a] => Ok(a),
            _ => Err(format!(":{what} takes one argument, e.g. {}", example(what))),
        }
    };
    let act = |a: Action| Ok(Command::Actions(vec![a]));
    match name {
        "" => Err("empty command: type :help for the list".into()),
        "q" | "quit" | "q!" => act(Action::Quit),
        "help" | "h" => act(Action::ToggleHelp),
        "ray" => match args.as_slice() {
            ["camera" | "cam"] => act(Action::RayFromCamera(None)),
            ["camera" | "cam", n] => act(Action::RayFromCamera(Some(index(n, "ray camera")?))),
            [o, d] => Ok(Command::Actions(vec![Action::SetRay {
                origin: vec3(o, ":ray origin")?,
                dir: vec3(d, ":ray direction")?,
            }])),
            _ => Err(format!(":ray takes an origin and a direction, e.g. {}", example("ray"))),
        },
        "origin" | "o" => act(Action::SetOrigin(vec3(one("origin")?, ":origin")?)),
        "dir" | "d" => act(Action::SetDir(vec3(one("dir")?, ":dir")?)),
        "tri" | "t" => {
            let a = one("tri")?;
            if a == "next" || a == "prev" {
                act(Action::FocusInMesh(if a == "next" { 1 } else { -1 }))
            } else if a.contains('/') {
                let parts: Vec<&str> = a.split('/').collect();
                let nums: Result<Vec<usize>, _> = parts.iter().map(|p| p.trim().parse::<usize>()).collect();
                match nums {
                    Ok(n) if n.len() == 4 => Ok(Command::TriangleByOrigin([n[0], n[1], n[2], n[3]])),
                    _ => Err(format!(":tri {a}: expected node/mesh/primitive/local, four whole numbers")),
                }
            } else {
                let n = a.parse::<usize>().map_err(|_| format!(":tri {a}: expected a triangle index"))?;
                act(Action::FocusTriangle(n))
            }
        }
        "hit" | "follow" => act(Action::FollowHit),
        "aim" => act(Action::AimAtCentroid),
        "cam" | "camera" => match args.as_slice() {
            [e, t] | [e, t, _] => {
                let fov = match args.get(2) {
                    Some(f) => {
                        let v = f.parse::<f64>().map_err(|_| format!(":cam: fov '{f}' is not a number"))?;
                        if !(v > 0.0 && v < 180.0) {
                            return Err(format!(":cam: fov {v} must be between 0 and 180 degrees"));
                        }
                        Some(v)
                    }
                    None => None,
                };
                let eye = vec3(e, ":cam eye")?;
                let target = vec3(t, ":cam target")?;
                for (v, what) in [(eye, "eye"), (target, "target")] {
                    if !v.is_finite() || v.abs().max_element() > crate::geom::RAY_LIMIT {
                        return Err(format!(":cam: the {what} must be finite and within ±1e100"));
                    }
                }
                if eye == target {
                    return Err(":cam: eye and target must differ".into());
                }
                act(Action::SetCamera { eye, target, fov })
            }
            _ => Err(format!(":cam takes eye and target (and a fov), e.g. {}", example("cam"))),
        },
        "frame" => match args.as_slice() {
            [] => act(Action::FrameAll),
            ["node", rest @ ..] => act(Action::FrameNode(node_arg(rest, "frame node")?)),
            _ => Err(":frame takes nothing (the whole scene) or node [N]".into()),
        },
        "view" => match args.as_slice() {
            ["ray"] => Ok(Command::Set(Setting::ViewAlongRay, Some(true))),
            ["free"] => act(Action::ViewFree),
            ["next"] => act(Action::CycleCamera),
            ["camera" | "cam"] => act(Action::ViewCamera(None)),
            ["camera" | "cam", n] => act(Action::ViewCamera(Some(index(n, "view camera")?))),
            _ => Err(":view takes ray, free, next or camera N".into()),
        },
        "cameras" => act(Action::ViewCamera(None)),
        "scene" => match args.as_slice() {
            ["next"] => act(Action::CycleScene(1)),
            ["prev"] => act(Action::CycleScene(-1)),
            [n] => act(Action::SwitchScene(index(n, "scene")?)),
            _ => Err(":scene takes a scene number, next or prev, e.g. :scene 1".into()),
        },
        "tree" | "nodes" => match args.as_slice() {
            ["keys" | "select"] => act(Action::ToggleNodeKeys),
            _ => Ok(Command::Set(Setting::ScenePanel, on_off(args.first().copied(), "tree")?)),
        },
        "node" => match args.as_slice() {
            ["hit"] => act(Action::SelectHitNode),
            [n] => act(Action::SelectNode(index(n, "node")?)),
            _ => Err(":node takes a node number or hit, e.g. :node 3".into()),
        },
        "find" => {
            let name =
                if rest == "node" { "" } else { rest.strip_prefix("node ").map(str::trim).unwrap_or(rest) };
            if name.is_empty() {
                return Err(":find node NAME: give a node's name (or part of it)".into());
            }
            act(Action::FindNode(name.to_string()))
        }
        "hide" => act(Action::SetHidden(node_arg(&args, "hide")?, true)),
        "show" => match args.as_slice() {
            ["all"] => act(Action::ShowAll),
            _ => act(Action::SetHidden(node_arg(&args, "show")?, false)),
        },
        "isolate" => act(Action::Isolate(node_arg(&args, "isolate")?)),
        "expand" | "collapse" => {
            let open = name == "expand";
            match args.as_slice() {
                [] => act(Action::ExpandSelected(open)),
                ["all"] => act(Action::ExpandAll(None, open)),
                [n] => act(Action::ExpandAll(Some(index(n, name)?), open)),
                _ => Err(format!(":{name} takes a node number, all, or none for the selected node")),
            }
        }
        "reset" => match args.as_slice() {
            [] | ["ray"] => act(Action::ResetRay),
            ["camera" | "cam"] => act(Action::ResetCamera),
            ["all"] => Ok(Command::Actions(vec![Action::ResetRay, Action::ResetCamera])),
            _ => Err(":reset takes ray, camera or all".into()),
        },
        "rules" => match args.as_slice() {
            ["assignment"] => Ok(Command::Set(Setting::AssignmentRules, Some(true))),
            ["standard"] => Ok(Command::Set(Setting::AssignmentRules, Some(false))),
            [] => Ok(Command::Set(Setting::AssignmentRules, None)),
            _ => Err(":rules takes assignment or standard".into()),
        },
        "anim" => Ok(Command::Set(Setting::Animation, on_off(args.first().copied(), "anim")?)),
        "tick" => {
            let n = one("tick")?;
            let n: u32 = n.parse().map_err(|_| format!(":tick {n}: expected a whole number of ticks"))?;
            act(Action::Tick(n.min(crate::input::MAX_TICKS)))
        }
        "step" => match args.as_slice() {
            ["fine"] => Ok(Command::Set(Setting::Coarse, Some(false))),
            ["coarse"] => Ok(Command::Set(Setting::Coarse, Some(true))),
            _ => Err(":step takes fine or coarse".into()),
        },
        "mode" => Ok(Command::Mode(one("mode")?.to_string())),
        "color" | "colour" => Ok(Command::Color(one("color")?.to_string())),
        "grid" => Ok(Command::Set(Setting::Grid, on_off(args.first().copied(), "grid")?)),
        "panel" => Ok(Command::Set(Setting::Panel, on_off(args.first().copied(), "panel")?)),
        "walk" | "walkthrough" => {
            Ok(Command::Set(Setting::Walkthrough, on_off(args.first().copied(), "walk")?))
        }
        "fractions" => Ok(Command::Set(Setting::Fractions, on_off(args.first().copied(), "fractions")?)),
        "method" => match args.as_slice() {
            ["cramer"] => Ok(Command::Set(Setting::Cramer, Some(true))),
            ["elimination" | "gauss"] => Ok(Command::Set(Setting::Cramer, Some(false))),
            [] => Ok(Command::Set(Setting::Cramer, None)),
            _ => Err(":method takes elimination or cramer".into()),
        },
        "page" => match args.as_slice() {
            ["next"] => act(Action::WalkStep(1)),
            ["prev"] => act(Action::WalkStep(-1)),
            ["first"] => act(Action::WalkJump(false)),
            ["last"] => act(Action::WalkJump(true)),
            _ => Err(":page takes next, prev, first or last".into()),
        },
        "along" => match args.as_slice() {
            ["next"] => act(Action::CycleAlongRay(1)),
            ["prev"] => act(Action::CycleAlongRay(-1)),
            _ => Err(":along takes next or prev (the triangles the ray crosses)".into()),
        },
        "precision" | "prec" => {
            let n = one("precision")?;
            match n.parse::<usize>() {
                Ok(v) if v <= crate::walkthrough::text::MAX_DECIMALS => act(Action::SetPrecision(v)),
                _ => Err(format!(
                    ":precision {n}: expected a whole number of decimal places from 0 to {}",
                    crate::walkthrough::text::MAX_DECIMALS
                )),
            }
        }
        "export" | "export!" => {
            let path = rest.to_string();
            if path.is_empty() {
                return Err(":export takes a file name, e.g. :export notes.md".into());
            }
            Ok(Command::Export { path, force: name.ends_with('!') })
        }
        other => Err(format!(":{other}: unknown command (type :help for the list)")),
    }
}

fn example(what: &str) -> &'static str {
    match what {
        "ray" => ":ray 0,-3,2 4,4,1",
        "origin" => ":origin 0,-3,2",
        "dir" => ":dir 4,4,1",
        "tri" => ":tri 17",
        "cam" => ":cam 0,0,10 0,0,0 60",
        "tick" => ":tick 30",
        "mode" => ":mode braille",
        "color" => ":color 256",
        "precision" => ":precision 6",
        _ => ":help",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_parse() {
        assert_eq!(
            parse("ray 0,-3,2 4,4,1").unwrap(),
            Command::Actions(vec![Action::SetRay {
                origin: DVec3::new(0.0, -3.0, 2.0),
                dir: DVec3::new(4.0, 4.0, 1.0)
            }])
        );
        assert_eq!(parse("tri 17").unwrap(), Command::Actions(vec![Action::FocusTriangle(17)]));
        assert_eq!(parse("tri 1/0/0/5").unwrap(), Command::TriangleByOrigin([1, 0, 0, 5]));
        assert_eq!(parse("tri next").unwrap(), Command::Actions(vec![Action::FocusInMesh(1)]));
        assert_eq!(parse("tri prev").unwrap(), Command::Actions(vec![Action::FocusInMesh(-1)]));
        assert_eq!(parse("ray camera 1").unwrap(), Command::Actions(vec![Action::RayFromCamera(Some(1))]));
        assert_eq!(parse("view camera 0").unwrap(), Command::Actions(vec![Action::ViewCamera(Some(0))]));
        assert_eq!(parse("view free").unwrap(), Command::Actions(vec![Action::ViewFree]));
        assert_eq!(parse("view next").unwrap(), Command::Actions(vec![Action::CycleCamera]));
        assert_eq!(parse("scene 1").unwrap(), Command::Actions(vec![Action::SwitchScene(1)]));
        assert_eq!(parse("scene next").unwrap(), Command::Actions(vec![Action::CycleScene(1)]));
        assert_eq!(
            parse("find node Not Shiny Parent").unwrap(),
            Command::Actions(vec![Action::FindNode("Not Shiny Parent".into())])
        );
        assert_eq!(parse("hide 3").unwrap(), Command::Actions(vec![Action::SetHidden(Some(3), true)]));
        assert_eq!(parse("hide").unwrap(), Command::Actions(vec![Action::SetHidden(None, true)]));
        assert_eq!(parse("show all").unwrap(), Command::Actions(vec![Action::ShowAll]));
        assert_eq!(parse("isolate 2").unwrap(), Command::Actions(vec![Action::Isolate(Some(2))]));
        assert_eq!(parse("frame node 4").unwrap(), Command::Actions(vec![Action::FrameNode(Some(4))]));
        assert_eq!(parse("expand all").unwrap(), Command::Actions(vec![Action::ExpandAll(None, true)]));
        assert_eq!(parse("collapse").unwrap(), Command::Actions(vec![Action::ExpandSelected(false)]));
        assert_eq!(parse("tree off").unwrap(), Command::Set(Setting::ScenePanel, Some(false)));
        assert_eq!(parse("node 7").unwrap(), Command::Actions(vec![Action::SelectNode(7)]));
        assert_eq!(parse("rules assignment").unwrap(), Command::Set(Setting::AssignmentRules, Some(true)));
        assert_eq!(
            parse("cam 0,0,10 0,0,0 60").unwrap(),
            Command::Actions(vec![Action::SetCamera {
                eye: DVec3::new(0.0, 0.0, 10.0),
                target: DVec3::ZERO,
                fov: Some(60.0)
            }])
        );
    }

    #[test]
    fn errors_are_clear() {
        assert_eq!(
            parse("ray 1,2,3").unwrap_err(),
            ":ray takes an origin and a direction, e.g. :ray 0,-3,2 4,4,1"
        );
        assert_eq!(parse("frob").unwrap_err(), ":frob: unknown command (type :help for the list)");
        assert!(parse("dir 1,2").unwrap_err().contains("expected three numbers"));
        assert!(parse("cam 1,1,1 1,1,1").unwrap_err().contains("must differ"));
        assert!(parse("tri x").is_err());
        assert_eq!(parse("precision 6").unwrap(), Command::Actions(vec![Action::SetPrecision(6)]));
        assert!(parse("precision 18").unwrap_err().contains("from 0 to 17"));
        assert_eq!(parse("precision").unwrap_err(), ":precision takes one argument, e.g. :precision 6");
        assert_eq!(parse("scene x").unwrap_err(), ":scene x: expected a whole number");
        assert_eq!(parse("find node").unwrap_err(), ":find node NAME: give a node's name (or part of it)");
        assert!(parse("view camera").is_ok(), "without a number it lists the cameras");
        assert!(parse("hide 1 2").is_err());
    }
}
