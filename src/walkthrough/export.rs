//! The walkthrough as a document: Markdown with `$$` blocks, or LaTeX with amsmath and
//! `pmatrix`/`array` — for lecture notes. Both come from the same pages as the TUI.

use std::path::Path;

use super::text::tex_num;
use super::{Block, Mark, Page, Walkthrough, text};
use crate::app::App;
use crate::fmt::vec_short;
use crate::report::{CastReport, verdict_line};
use crate::scene::Scene;

fn pages(scene: &Scene, report: &CastReport, cramer: bool) -> Walkthrough {
    let mut w = Walkthrough::new();
    w.cramer = cramer;
    w.rebuild(scene, report.focus, report.solution.as_ref(), &report.ray, report.rules);
    w
}

fn header(scene: &Scene, report: &CastReport) -> Vec<String> {
    let mut lines = vec![
        format!("Scene: {} ({} triangles)", scene.name, scene.len()),
        format!("Ray: r = {}, d = {}", vec_short(report.ray.origin), vec_short(report.ray.dir)),
    ];
    match report.focus {
        Some(f) => lines.push(format!("Triangle: {}", crate::report::origin_line(scene, f))),
        None => lines.push("Triangle: none (the ray hits nothing)".into()),
    }
    if let Some(s) = &report.solution {
        lines.push(format!("Verdict: {}", verdict_line(s, report.rules)));
    }
    if report.rules.assignment {
        lines.push("Rules: assignment (t ≥ 0 ignored)".into());
    }
    lines
}

/// The whole walkthrough as Markdown (GitHub/Pandoc math: `$$ … $$`).
pub fn markdown(scene: &Scene, report: &CastReport) -> String {
    let mut out = String::from("# Ray–triangle intersection, step by step\n\n");
    for l in header(scene, report) {
        out.push_str(&format!("- {l}\n"));
    }
    let main = pages(scene, report, false);
    let exact = main.exact_available;
    out.push('\n');
    for (k, p) in main.pages.iter().enumerate() {
        md_page(&mut out, k + 1, p, exact);
    }
    if report.solution.as_ref().is_some_and(|s| s.x.is_some()) {
        out.push_str("\n---\n\n## Appendix: Cramer's rule and other conventions\n\n");
        let alt = pages(scene, report, true);
        let skip = alt.pages.iter().position(|p| p.title.starts_with("Cramer")).unwrap_or(0);
        for (k, p) in alt.pages.iter().enumerate().skip(skip) {
            if p.title.starts_with("The four conditions") {
                continue;
            }
            md_page(&mut out, k + 1, p, exact);
        }
    }
    out
}

fn md_page(out: &mut String, n: usize, p: &Page, exact: bool) {
    out.push_str(&format!("## {n}. {}\n\n", p.title));
    for b in &p.blocks {
        match b {
            Block::Text(t) => out.push_str(&format!("{t}\n\n")),
            Block::Eq { latex, .. } => out.push_str(&format!("$$\n{latex}\n$$\n\n")),
            Block::Matrix { .. } => out.push_str(&format!("$$\n{}\n$$\n\n", tex_matrix(b, exact))),
            Block::Holds(h) => out.push_str(&format!("*Now:* {h}.\n\n")),
            Block::Check { label, value, holds, meaning } => out.push_str(&format!(
                "- {label}: {} {} — {meaning}\n",
                text::num(*value, exact),
                if *holds { "✓" } else { "✗" }
            )),
            Block::Verdict { hit, text } => out.push_str(&format!(
                "\n**{}** — {}\n\n",
                if *hit { "HIT" } else { "MISS" },
                strip_verdict(text)
            )),
        }
    }
}

fn strip_verdict(t: &str) -> &str {
    t.trim_start_matches("HIT").trim_start_matches("MISS").trim_start_matches(" — ").trim()
}

/// A matrix block as a LaTeX array with its column and row labels, the pivot boxed and
/// changed entries in bold.
fn tex_matrix(b: &Block, exact: bool) -> String {
    let Block::Matrix { cols, rows, cells, marks, augmented } = b else { return String::new() };
    let n = cells.first().map(|r| r.len()).unwrap_or(0);
    let mut spec = String::new();
    if !rows.is_empty() {
        spec.push_str("r|");
    }
    for j in 0..n {
        if *augmented && j + 1 == n {
            spec.push('|');
        }
        spec.push('r');
    }
    let mut s = format!("\\left[\\begin{{array}}{{{spec}}}\n");
    let label = |c: &str| format!("\\scriptstyle {}", tex_text_math(c));
    let mut head: Vec<String> = cols.iter().map(|c| label(c)).collect();
    if !rows.is_empty() {
        head.insert(0, String::new());
    }
    s.push_str(&head.join(" & "));
    s.push_str(" \\\\ \\hline\n");
    for (i, row) in cells.iter().enumerate() {
        let mut items: Vec<String> = row
            .iter()
            .enumerate()
            .map(|(j, v)| {
                let t = tex_num(*v, exact);
                match marks[i][j] {
                    Mark::Pivot => format!("\\boxed{{{t}}}"),
                    Mark::Changed => format!("\\mathbf{{{t}}}"),
                    Mark::Pending => "\\cdot".to_string(),
                    Mark::None => t,
                }
            })
            .collect();
        if let Some(r) = rows.get(i) {
            items.insert(0, format!("{}_{}", &r[..1], &r[1..]));
        }
        s.push_str(&items.join(" & "));
        s.push_str(if i + 1 < cells.len() { " \\\\\n" } else { "\n" });
    }
    s.push_str("\\end{array}\\right]");
    s
}

/// Unicode maths in a label (a − b) as LaTeX math.
fn tex_text_math(s: &str) -> String {
    s.replace('−', "-").replace('β', "\\beta ").replace('γ', "\\gamma ").replace(' ', "")
}

/// Escapes text for LaTeX and turns the Unicode maths we use into LaTeX.
pub fn tex_text(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 16);
    for c in s.chars() {
        match c {
            '\\' => out.push_str("\\textbackslash{}"),
            '{' | '}' | '$' | '&' | '#' | '_' | '%' => {
                out.push('\\');
                out.push(c);
            }
            '^' => out.push_str("\\^{}"),
            '~' => out.push_str("\\~{}"),
            'α' => out.push_str("$\\alpha$"),
            'β' => out.push_str("$\\beta$"),
            'γ' => out.push_str("$\\gamma$"),
            'κ' => out.push_str("$\\kappa$"),
            '≥' => out.push_str("$\\geq$"),
            '≤' => out.push_str("$\\leq$"),
            '−' => out.push_str("$-$"),
            '·' => out.push_str("$\\cdot$"),
            '×' => out.push_str("$\\times$"),
            '←' => out.push_str("$\\leftarrow$"),
            '→' => out.push_str("$\\rightarrow$"),
            '↔' => out.push_str("$\\leftrightarrow$"),
            '✓' => out.push_str("$\\checkmark$"),
            '✗' => out.push_str("$\\times$"),
            '—' => out.push_str("---"),
            '–' => out.push_str("--"),
            '′' => out.push('\''),
            '|' => out.push_str("$|$"),
            '<' => out.push_str("$<$"),
            '>' => out.push_str("$>$"),
            '“' | '”' | '"' => out.push_str("''"),
            c if c.is_ascii() => out.push(c),
            _ => out.push('?'),
        }
    }
    out
}

/// The whole walkthrough as a LaTeX document (amsmath, amssymb).
pub fn latex(scene: &Scene, report: &CastReport) -> String {
    let mut out = String::from(
        "\\documentclass{article}\n\\usepackage{amsmath,amssymb}\n\\usepackage[margin=2cm]{geometry}\n\\begin{document}\n\\section*{Ray--triangle intersection, step by step}\n\\begin{itemize}\n",
    );
    for l in header(scene, report) {
        out.push_str(&format!("\\item {}\n", tex_text(&l)));
    }
    out.push_str("\\end{itemize}\n");
    let main = pages(scene, report, false);
    let exact = main.exact_available;
    for (k, p) in main.pages.iter().enumerate() {
        tex_page(&mut out, k + 1, p, exact);
    }
    if report.solution.as_ref().is_some_and(|s| s.x.is_some()) {
        out.push_str("\\section*{Appendix: Cramer's rule and other conventions}\n");
        let alt = pages(scene, report, true);
        let skip = alt.pages.iter().position(|p| p.title.starts_with("Cramer")).unwrap_or(0);
        for (k, p) in alt.pages.iter().enumerate().skip(skip) {
            if p.title.starts_with("The four conditions") {
                continue;
            }
            tex_page(&mut out, k + 1, p, exact);
        }
    }
    out.push_str("\\end{document}\n");
    out
}

fn tex_page(out: &mut String, n: usize, p: &Page, exact: bool) {
    out.push_str(&format!("\\subsection*{{{n}. {}}}\n", tex_text(&p.title)));
    let mut in_list = false;
    for b in &p.blocks {
        let is_check = matches!(b, Block::Check { .. });
        if in_list && !is_check {
            out.push_str("\\end{itemize}\n");
            in_list = false;
        }
        match b {
            Block::Text(t) => out.push_str(&format!("{}\n\n", tex_text(t))),
            Block::Eq { latex, .. } => out.push_str(&format!("\\[\n{latex}\n\\]\n")),
            Block::Matrix { .. } => out.push_str(&format!("\\[\n{}\n\\]\n", tex_matrix(b, exact))),
            Block::Holds(h) => out.push_str(&format!("\\emph{{Now:}} {}.\n\n", tex_text(h))),
            Block::Check { label, value, holds, meaning } => {
                if !in_list {
                    out.push_str("\\begin{itemize}\n");
                    in_list = true;
                }
                out.push_str(&format!(
                    "\\item {}: ${}$ {} --- {}\n",
                    tex_text(label),
                    tex_num(*value, exact),
                    if *holds { "$\\checkmark$" } else { "$\\times$" },
                    tex_text(meaning)
                ));
            }
            Block::Verdict { hit, text } => out.push_str(&format!(
                "\\noindent\\textbf{{{}}} --- {}\n\n",
                if *hit { "HIT" } else { "MISS" },
                tex_text(strip_verdict(text))
            )),
        }
    }
    if in_list {
        out.push_str("\\end{itemize}\n");
    }
}

/// `:export FILE` — writes the current walkthrough (`.md` or `.tex`) atomically; refuses to
/// overwrite unless `force` (`:export! FILE`). Returns a message for the status line.
pub fn export_to_file(app: &App, path: &str, force: bool) -> Result<String, String> {
    let p = Path::new(path);
    let ext = p.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let report = CastReport {
        ray: app.ray,
        rules: app.rules,
        closest: app.hit,
        focus: app.focus,
        solution: app.solution.clone(),
    };
    let text = match ext.as_deref() {
        Some("md" | "markdown") => markdown(&app.scene, &report),
        Some("tex" | "latex") => latex(&app.scene, &report),
        _ => return Err(format!(":export {path}: the name must end in .md or .tex")),
    };
    crate::fsx::write_atomic(p, text.as_bytes(), force).map_err(|e| format!(":export {path}: {e}"))?;
    Ok(format!("wrote {path} ({} bytes)", text.len()))
}
