//! The `:` command line: text → typed actions, with clear errors. Every setting reachable by
//! a key is reachable here too, with exact values; names (colour depths, cell modes) are the
//! ones their types parse, the same as on the command line.

use glam::DVec3;

use super::action::{Action, Setting};
use crate::render::{CellMode, ColorMode};
use crate::scene::TriangleOrigin;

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

/// What Tab completes at the end of `line` (without ':'): where the word being typed starts
/// (a byte index) and the words that may stand there, sorted — command names first, then
/// the closed sets of their arguments (from [`super::keymap::COMMANDS`]), scene and camera numbers, node
/// names after `find node`.
pub fn completions(line: &str, scenes: usize, cameras: usize, nodes: &[String]) -> (usize, Vec<String>) {
    let start = line.rfind(char::is_whitespace).map_or(0, |i| i + 1);
    let (done, partial) = (&line[..start], &line[start..]);
    let words: Vec<&str> = done.split_whitespace().collect();
    let numbers = |n: usize| (0..n).map(|i| i.to_string()).collect::<Vec<_>>();
    let mut out: Vec<String> = match words.as_slice() {
        [] => super::keymap::COMMANDS
            .iter()
            .filter_map(|(syntax, _)| syntax.split_whitespace().next())
            .map(|n| n[1..].to_string())
            .collect(),
        ["scene"] => numbers(scenes).into_iter().chain(["next".into(), "prev".into()]).collect(),
        ["view" | "ray", "camera"] => numbers(cameras),
        ["find", "node"] => nodes.iter().filter(|n| !n.is_empty()).cloned().collect(),
        [name] => super::keymap::COMMANDS
            .iter()
            .filter(|(syntax, _)| syntax.split_whitespace().next() == Some(&format!(":{name}")))
            .filter_map(|(syntax, _)| syntax.split_whitespace().nth(1))
            .flat_map(|arg| arg.trim_matches(['[', ']']).split('|'))
            .filter(|w| !w.is_empty() && w.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit()))
            .map(str::to_string)
            .collect(),
        _ => Vec::new(),
    };
    out.retain(|c| c.starts_with(partial));
    out.sort();
    out.dedup();
    (start, out)
}

/// Parses one command line (without the leading ':') into the actions it asks for, in order.
pub fn parse(line: &str) -> Result<Vec<Action>, String> {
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
    let act = |a: Action| Ok(vec![a]);
    let set = |s: Setting, v: Option<bool>| Ok(vec![Action::Set(s, v)]);
    match name {
        "" => Err("empty command: type :help for the list".into()),
        "q" | "quit" | "q!" => act(Action::Quit),
        "help" | "h" => act(Action::ToggleHelp),
        "ray" => match args.as_slice() {
            ["camera" | "cam"] => act(Action::RayFromCamera(None)),
            ["camera" | "cam", n] => act(Action::RayFromCamera(Some(index(n, "ray camera")?))),
            [o, d] => {
                act(Action::SetRay { origin: vec3(o, ":ray origin")?, dir: vec3(d, ":ray direction")? })
            }
            _ => Err(format!(":ray takes an origin and a direction, e.g. {}", example("ray"))),
        },
        "origin" | "o" => act(Action::SetOrigin(vec3(one("origin")?, ":origin")?)),
        "dir" | "d" => act(Action::SetDir(vec3(one("dir")?, ":dir")?)),
        "tri" | "t" if args.len() == 3 => {
            let v = [vec3(args[0], ":tri a")?, vec3(args[1], ":tri b")?, vec3(args[2], ":tri c")?];
            act(Action::TypedTriangle(v))
        }
        "tri" | "t" => {
            let a = one("tri")?;
            if a == "next" || a == "prev" {
                act(Action::FocusInMesh(if a == "next" { 1 } else { -1 }))
            } else if a.contains('/') {
                let parts: Vec<&str> = a.split('/').collect();
                let nums: Result<Vec<usize>, _> = parts.iter().map(|p| p.trim().parse::<usize>()).collect();
                match nums {
                    Ok(n) if n.len() == 4 => act(Action::FocusByOrigin(TriangleOrigin {
                        node: n[0],
                        mesh: n[1],
                        primitive: n[2],
                        instance: None,
                        local: n[3],
                    })),
                    Ok(n) if n.len() == 5 => act(Action::FocusByOrigin(TriangleOrigin {
                        node: n[0],
                        instance: Some(n[1]),
                        mesh: n[2],
                        primitive: n[3],
                        local: n[4],
                    })),
                    _ => Err(format!(
                        ":tri {a}: expected node/mesh/primitive/local (or node/instance/mesh/primitive/local), whole numbers"
                    )),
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
            ["ray"] => set(Setting::ViewAlongRay, Some(true)),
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
            _ => set(Setting::ScenePanel, on_off(args.first().copied(), "tree")?),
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
        "answer" => {
            if rest.is_empty() {
                return Err(
                    ":answer TEXT: give the answer, e.g. :answer -1/2, :answer 3, :answer miss".into()
                );
            }
            act(Action::AnswerText(rest.to_string()))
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
            ["all"] => Ok(vec![Action::ResetRay, Action::ResetCamera]),
            _ => Err(":reset takes ray, camera or all".into()),
        },
        "rules" => match args.as_slice() {
            ["assignment"] => set(Setting::AssignmentRules, Some(true)),
            ["standard"] => set(Setting::AssignmentRules, Some(false)),
            [] => set(Setting::AssignmentRules, None),
            _ => Err(":rules takes assignment or standard".into()),
        },
        "anim" => set(Setting::Animation, on_off(args.first().copied(), "anim")?),
        "tick" => {
            let n = one("tick")?;
            let n: u32 = n.parse().map_err(|_| format!(":tick {n}: expected a whole number of ticks"))?;
            act(Action::Tick(n.min(crate::input::MAX_TICKS)))
        }
        "step" => match args.as_slice() {
            ["fine"] => set(Setting::Coarse, Some(false)),
            ["coarse"] => set(Setting::Coarse, Some(true)),
            _ => Err(":step takes fine or coarse".into()),
        },
        "shade" | "shading" => match args.as_slice() {
            [] => act(Action::SetShading(None)),
            [s] => act(Action::SetShading(Some(s.parse().map_err(|e| format!(":shade {e}"))?))),
            _ => Err(":shade takes material, flat, normals, triangle-id or depth".into()),
        },
        "mode" => {
            let m = one("mode")?;
            act(Action::SetCellMode(m.parse::<CellMode>().map_err(|e| format!(":mode {e}"))?))
        }
        "color" | "colour" => {
            let c = one("color")?;
            act(Action::SetColorMode(c.parse::<ColorMode>().map_err(|e| format!(":color {e}"))?))
        }
        "warnings" => act(Action::ShowWarnings),
        "theme" => {
            let t = one("theme")?;
            let bg = crate::render::color::Background::parse(t)
                .ok_or_else(|| format!(":theme {}: not dark or light", crate::safe::safe(t)))?;
            act(Action::SetTheme(bg))
        }
        "grid" => set(Setting::Grid, on_off(args.first().copied(), "grid")?),
        "panel" => set(Setting::Panel, on_off(args.first().copied(), "panel")?),
        "walk" | "walkthrough" => set(Setting::Walkthrough, on_off(args.first().copied(), "walk")?),
        "signs" => set(Setting::SignLines, on_off(args.first().copied(), "signs")?),
        "alpha" => set(Setting::Alpha, on_off(args.first().copied(), "alpha")?),
        "practice" => set(Setting::Practice, on_off(args.first().copied(), "practice")?),
        "predict" => set(Setting::Predict, on_off(args.first().copied(), "predict")?),
        "sweep" => match args.as_slice() {
            ["next"] => act(Action::SweepJump(1)),
            ["prev"] => act(Action::SweepJump(-1)),
            _ => set(Setting::Sweep, on_off(args.first().copied(), "sweep")?),
        },
        "fractions" => set(Setting::Fractions, on_off(args.first().copied(), "fractions")?),
        "method" => match args.as_slice() {
            ["cramer"] => set(Setting::Cramer, Some(true)),
            ["elimination" | "gauss"] => set(Setting::Cramer, Some(false)),
            [] => set(Setting::Cramer, None),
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
            act(Action::Export { path, force: name.ends_with('!') })
        }
        "record" | "record!" => {
            use super::effect::RecordRequest as R;
            let force = name.ends_with('!');
            let (what, file) =
                rest.split_once(char::is_whitespace).map_or((rest, ""), |(w, f)| (w, f.trim()));
            match (what, file) {
                ("", _) => act(Action::Record(R::Status)),
                ("start", "") => {
                    Err(":record start takes a file name, e.g. :record start session.txt".into())
                }
                ("start", path) => act(Action::Record(R::Start { path: path.to_string(), force })),
                ("stop", "") => act(Action::Record(R::Stop)),
                ("stop", _) => Err(":record stop takes no file: the recording goes where it started".into()),
                (other, _) => Err(format!(":record {other}: expected start FILE or stop")),
            }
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
        "shade" | "shading" => ":shade normals",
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
            vec![Action::SetRay { origin: DVec3::new(0.0, -3.0, 2.0), dir: DVec3::new(4.0, 4.0, 1.0) }]
        );
        assert_eq!(parse("tri 17").unwrap(), vec![Action::FocusTriangle(17)]);
        assert_eq!(
            parse("tri 1/0/0/5").unwrap(),
            vec![Action::FocusByOrigin(TriangleOrigin {
                node: 1,
                mesh: 0,
                primitive: 0,
                instance: None,
                local: 5
            })]
        );
        assert_eq!(
            parse("tri 0/7/0/0/11").unwrap(),
            vec![Action::FocusByOrigin(TriangleOrigin {
                node: 0,
                mesh: 0,
                primitive: 0,
                instance: Some(7),
                local: 11
            })]
        );
        assert!(parse("tri 0/1/2").is_err());
        assert_eq!(parse("tri next").unwrap(), vec![Action::FocusInMesh(1)]);
        assert_eq!(parse("tri prev").unwrap(), vec![Action::FocusInMesh(-1)]);
        assert_eq!(parse("ray camera 1").unwrap(), vec![Action::RayFromCamera(Some(1))]);
        assert_eq!(parse("view camera 0").unwrap(), vec![Action::ViewCamera(Some(0))]);
        assert_eq!(parse("view free").unwrap(), vec![Action::ViewFree]);
        assert_eq!(parse("view next").unwrap(), vec![Action::CycleCamera]);
        assert_eq!(parse("scene 1").unwrap(), vec![Action::SwitchScene(1)]);
        assert_eq!(parse("scene next").unwrap(), vec![Action::CycleScene(1)]);
        assert_eq!(
            parse("find node Not Shiny Parent").unwrap(),
            vec![Action::FindNode("Not Shiny Parent".into())]
        );
        assert_eq!(parse("hide 3").unwrap(), vec![Action::SetHidden(Some(3), true)]);
        assert_eq!(parse("hide").unwrap(), vec![Action::SetHidden(None, true)]);
        assert_eq!(parse("show all").unwrap(), vec![Action::ShowAll]);
        assert_eq!(parse("isolate 2").unwrap(), vec![Action::Isolate(Some(2))]);
        assert_eq!(parse("frame node 4").unwrap(), vec![Action::FrameNode(Some(4))]);
        assert_eq!(parse("expand all").unwrap(), vec![Action::ExpandAll(None, true)]);
        assert_eq!(parse("collapse").unwrap(), vec![Action::ExpandSelected(false)]);
        assert_eq!(parse("tree off").unwrap(), vec![Action::Set(Setting::ScenePanel, Some(false))]);
        assert_eq!(parse("node 7").unwrap(), vec![Action::SelectNode(7)]);
        assert_eq!(
            parse("rules assignment").unwrap(),
            vec![Action::Set(Setting::AssignmentRules, Some(true))]
        );
        assert_eq!(
            parse("cam 0,0,10 0,0,0 60").unwrap(),
            vec![Action::SetCamera { eye: DVec3::new(0.0, 0.0, 10.0), target: DVec3::ZERO, fov: Some(60.0) }]
        );
    }

    /// The names of colour depths and cell modes are their types', so `:color none` and
    /// `--color none` agree (#13).
    #[test]
    fn names_are_the_types_own() {
        assert_eq!(parse("color none").unwrap(), vec![Action::SetColorMode(ColorMode::Mono)]);
        assert_eq!(parse("color 256").unwrap(), vec![Action::SetColorMode(ColorMode::Ansi256)]);
        use crate::render::color::Background;
        assert_eq!(parse("theme light").unwrap(), vec![Action::SetTheme(Background::Light)]);
        assert_eq!(parse("theme DARK").unwrap(), vec![Action::SetTheme(Background::Dark)]);
        assert!(parse("theme solarized").unwrap_err().contains("not dark or light"));
        assert_eq!(parse("mode half-block").unwrap(), vec![Action::SetCellMode(CellMode::HalfBlock)]);
        assert_eq!(parse("mode ASCII").unwrap(), vec![Action::SetCellMode(CellMode::Ascii)]);
        assert!(parse("color sepia").unwrap_err().contains("expected truecolor, 256, 16 or mono"));
        assert!(parse("mode sixel").unwrap_err().contains("expected halfblock, braille or ascii"));
        for name in ["truecolor", "24bit", "256", "16", "mono", "none"] {
            let ours = name.parse::<ColorMode>().unwrap();
            let clap = <ColorMode as clap::ValueEnum>::from_str(name, true).unwrap();
            assert_eq!(ours, clap, "{name}");
            assert_eq!(ours.to_string().parse::<ColorMode>().unwrap(), ours, "{name} round-trips");
        }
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
        assert_eq!(parse("precision 6").unwrap(), vec![Action::SetPrecision(6)]);
        assert!(parse("precision 18").unwrap_err().contains("from 0 to 17"));
        assert_eq!(parse("precision").unwrap_err(), ":precision takes one argument, e.g. :precision 6");
        assert_eq!(parse("scene x").unwrap_err(), ":scene x: expected a whole number");
        assert_eq!(parse("find node").unwrap_err(), ":find node NAME: give a node's name (or part of it)");
        assert!(parse("view camera").is_ok(), "without a number it lists the cameras");
        assert!(parse("hide 1 2").is_err());
    }

    #[test]
    fn tab_completes_names_then_closed_arguments() {
        let c = |line: &str| completions(line, 2, 3, &["Cube".into(), "Camera rig".into()]);
        assert_eq!(c("th"), (0, vec!["theme".to_string()]));
        assert_eq!(c("co"), (0, vec!["collapse".to_string(), "color".to_string()]));
        assert_eq!(c("color "), (6, vec!["16".into(), "256".into(), "mono".into(), "truecolor".into()]));
        assert_eq!(c("grid o").1, vec!["off".to_string(), "on".to_string()]);
        assert_eq!(c("tree ").1, vec!["keys".to_string(), "off".to_string(), "on".to_string()]);
        assert_eq!(c("scene ").1, vec!["0".to_string(), "1".into(), "next".into(), "prev".into()]);
        assert_eq!(c("view camera ").1, vec!["0".to_string(), "1".into(), "2".into()]);
        assert_eq!(c("view ").1, vec!["camera".to_string(), "free".into(), "next".into(), "ray".into()]);
        assert_eq!(c("find node C").1, vec!["Camera rig".to_string(), "Cube".into()]);
        assert_eq!(c("ray 0,0,5 ").1, Vec::<String>::new(), "numbers are typed, not completed");
        // Every completed name is a command the parser knows.
        for name in c("").1 {
            let err = parse(&name).err().unwrap_or_default();
            assert!(!err.contains("unknown command"), "{name}: {err}");
        }
    }
}
