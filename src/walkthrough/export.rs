//! The walkthrough as a document: Markdown with `$$` blocks, or LaTeX with amsmath and
//! `pmatrix`/`array` — for lecture notes. Both come from the same pages as the TUI.

use crate::safe::{md_escape as md_text, safe};
use std::path::Path;

use super::text::{NumFmt, tex_num};
use super::{Block, Mark, Page, build, text};
use crate::fmt::vec_short;
use crate::report::CastReport;
use crate::scene::Scene;

/// The walkthrough of a report as a document: its header lines, the main pages
/// (elimination), the appendix (Cramer's rule and the convention translator), and how the
/// numbers are shown.
struct Doc {
    header: Vec<String>,
    main: Vec<Page>,
    appendix: Vec<Page>,
    fmt: NumFmt,
}

fn doc(scene: &Scene, report: &CastReport, fmt: NumFmt) -> Doc {
    let mut header = vec![
        format!(
            "Scene: {} ({} triangle{})",
            safe(&scene.name),
            scene.len(),
            if scene.len() == 1 { "" } else { "s" }
        ),
        format!("Ray: r = {}, d = {}", vec_short(report.ray.origin), vec_short(report.ray.dir)),
    ];
    let (main, appendix, fmt) = match (report.focus, &report.solution) {
        (Some(f), Some(s)) => {
            let tri = scene.triangle(f);
            header.push(format!("Triangle: {}", crate::report::origin_line(scene, f)));
            header.push(format!(
                "Vertices: a = {}, b = {}, c = {}",
                vec_short(tri.a),
                vec_short(tri.b),
                vec_short(tri.c)
            ));
            header.push(format!("Verdict: {}", report.verdict(s)));
            let main = build(&tri, &report.ray, s, report.rules, fmt, false);
            let shown = fmt.with_exact(fmt.exact && main.exact_unavailable.is_none());
            header.push(match (&main.exact_unavailable, fmt.exact) {
                (None, true) => "Numbers: exact fractions (every input is a small exact number)".into(),
                (Some(why), true) => format!("Numbers: decimals with {} places, because {why}", fmt.decimals),
                _ => format!("Numbers: decimals with {} places", fmt.decimals),
            });
            let appendix = if s.x.is_some() {
                let alt = build(&tri, &report.ray, s, report.rules, fmt, true);
                alt.pages.into_iter().filter(|p| !main.pages.iter().any(|m| m.title == p.title)).collect()
            } else {
                Vec::new()
            };
            (main.pages, appendix, shown)
        }
        _ => {
            header.push("Triangle: none (the ray hits nothing)".into());
            (Vec::new(), Vec::new(), fmt.with_exact(false))
        }
    };
    if report.rules.assignment {
        header.push("Rules: assignment (t ≥ 0 ignored)".into());
    }
    Doc { header, main, appendix, fmt }
}

/// The whole walkthrough as Markdown (GitHub/Pandoc math: `$$ … $$` on lines of their own).
pub fn markdown(scene: &Scene, report: &CastReport, fmt: NumFmt) -> String {
    with_pandoc_header(&markdown_body(&doc(scene, report, fmt)))
}

/// A Markdown document with a YAML header that declares, for pandoc's default PDF engine
/// (pdflatex), every non-ASCII character it uses: `pandoc notes.md -o notes.pdf` then
/// typesets β as \beta instead of stopping at "Unicode character β not set up".
pub fn with_pandoc_header(md: &str) -> String {
    let mut chars: Vec<char> = md.chars().filter(|c| !c.is_ascii()).collect();
    chars.sort_unstable();
    chars.dedup();
    if chars.is_empty() {
        return md.to_string();
    }
    let mut out = String::from("---\nheader-includes: |\n");
    for c in chars {
        let tex = match (tex_accent(c), tex_symbol(c)) {
            (Some(t), _) => t.to_string(),
            (None, Some(m)) => format!("\\ensuremath{{{m}}}"),
            (None, None) => match tex_text(&c.to_string()).as_str() {
                t if t.is_ascii() && t != "?" => t.to_string(),
                _ => "?".to_string(),
            },
        };
        out.push_str(&format!("  \\DeclareUnicodeCharacter{{{:04X}}}{{{tex}}}\n", c as u32));
    }
    out.push_str("---\n\n");
    out.push_str(md);
    out
}

fn markdown_body(d: &Doc) -> String {
    let mut out = String::from("# Ray–triangle intersection, step by step\n\n");
    for l in &d.header {
        out.push_str(&format!("- {}\n", md_text(l)));
    }
    out.push('\n');
    for (k, p) in d.main.iter().enumerate() {
        md_page(&mut out, &format!("{}", k + 1), p, d.fmt);
    }
    if !d.appendix.is_empty() {
        out.push_str("---\n\n## Appendix: Cramer's rule and other conventions\n\n");
        for (k, p) in d.appendix.iter().enumerate() {
            md_page(&mut out, &format!("A{}", k + 1), p, d.fmt);
        }
    }
    while out.ends_with("\n\n") {
        out.pop();
    }
    out
}

fn md_page(out: &mut String, n: &str, p: &Page, fmt: NumFmt) {
    out.push_str(&format!("### {n}. {}\n\n", md_text(&p.title)));
    let mut in_list = false;
    for b in &p.blocks {
        let is_check = matches!(b, Block::Check { .. });
        if in_list && !is_check {
            out.push('\n');
            in_list = false;
        }
        match b {
            Block::Text(t) => out.push_str(&format!("{}\n\n", md_text(t))),
            Block::Figure(lines) => out.push_str(&format!("```text\n{}\n```\n\n", lines.join("\n"))),
            Block::Eq { latex, .. } => out.push_str(&format!("$$\n{latex}\n$$\n\n")),
            Block::Matrix { .. } => out.push_str(&format!("$$\n{}\n$$\n\n", tex_matrix(b, fmt, false))),
            Block::Holds(h) => out.push_str(&format!("*Now:* {}.\n\n", md_text(h))),
            Block::Check { label, value, holds, meaning } => {
                in_list = true;
                out.push_str(&format!(
                    "- {} {}: {} — {}\n",
                    if *holds { "✓" } else { "✗" },
                    md_text(label),
                    md_text(&text::num(*value, fmt)),
                    md_text(meaning)
                ));
            }
            Block::Verdict { hit, text } => out.push_str(&format!(
                "**{}** — {}\n\n",
                if *hit { "HIT" } else { "MISS" },
                md_text(strip_verdict(text))
            )),
        }
    }
    if in_list {
        out.push('\n');
    }
}

fn strip_verdict(t: &str) -> &str {
    t.trim_start_matches("HIT").trim_start_matches("MISS").trim_start_matches(" — ").trim()
}

/// A matrix block as a LaTeX array with its column and row labels, the pivot boxed and
/// changed entries in bold.
/// A matrix block in LaTeX maths. With `outside`, the row labels stand outside the brackets
/// (for LaTeX); without, they are the array's first column (for Markdown, whose MathJax and
/// KaTeX renderers know no `\noalign`).
fn tex_matrix(b: &Block, fmt: NumFmt, outside: bool) -> String {
    let Block::Matrix { cols, rows, cells, marks, augmented } = b else { return String::new() };
    let n = cells.first().map(|r| r.len()).unwrap_or(0);
    let inside = !outside && !rows.is_empty();
    let mut spec = String::from(if inside { "r|" } else { "" });
    for j in 0..n {
        if *augmented && j + 1 == n {
            spec.push('|');
        }
        spec.push('r');
    }
    let label = |c: &str| format!("\\scriptstyle {}", tex_text_math(c));
    let head: Vec<String> = cols.iter().map(|c| label(c)).collect();
    let body: Vec<String> = cells
        .iter()
        .enumerate()
        .map(|(i, row)| {
            let label = rows.get(i).filter(|_| inside).map(|r| format!("{}_{}", &r[..1], &r[1..]));
            label
                .into_iter()
                .chain(row.iter().enumerate().map(|(j, v)| {
                    let t = tex_num(*v, fmt);
                    match marks[i][j] {
                        Mark::Pivot => format!("\\boxed{{{t}}}"),
                        Mark::Changed => format!("\\mathbf{{{t}}}"),
                        Mark::Pending => "\\cdot".to_string(),
                        Mark::None => t,
                    }
                }))
                .collect::<Vec<_>>()
                .join(" & ")
        })
        .collect();
    let head_row = if inside { format!(" & {}", head.join(" & ")) } else { head.join(" & ") };
    let mut inner = format!("\\left[\\begin{{array}}{{{spec}}}\n{head_row} \\\\ \\hline\n");
    inner.push_str(&body.join(" \\\\\n"));
    inner.push_str("\n\\end{array}\\right]");
    if rows.is_empty() || inside {
        return inner;
    }
    // Row labels outside the brackets, as on screen: a column of their own whose rows are
    // as tall as the matrix's (each label carries its row's height as a phantom), with the
    // header row and the rule under it matched by a phantom and a skip.
    let mut labels = format!(
        "\\begin{{array}}{{r}}\n\\vphantom{{{}}} \\\\ \\noalign{{\\vskip\\arrayrulewidth}}\n",
        head.join(" ")
    );
    let named: Vec<String> = rows
        .iter()
        .zip(&body)
        .map(|(r, row)| format!("{}_{}\\vphantom{{{}}}", &r[..1], &r[1..], row.replace('&', " ")))
        .collect();
    labels.push_str(&named.join(" \\\\\n"));
    labels.push_str("\n\\end{array}");
    format!("{labels}\n{inner}")
}

/// Unicode maths in a label (a − b) as LaTeX math.
fn tex_text_math(s: &str) -> String {
    s.replace('−', "-").replace('β', "\\beta ").replace('γ', "\\gamma ").replace(' ', "")
}

/// Escapes text for LaTeX and turns the Unicode we use into LaTeX. Maths symbols become
/// `\ensuremath{…}` (never `$…$`, whose neighbours could fuse into `$$`); Latin-1 letters pass
/// through for T1 fonts; anything else becomes `?`, so the document always compiles.
pub fn tex_text(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 16);
    let mut chars = s.chars().peekable();
    // The character before, to tell an opening quote from a closing one.
    let mut before: Option<char> = None;
    while let Some(c) = chars.next() {
        let opens = before.is_none_or(|b| b.is_whitespace() || "([{—–-/".contains(b));
        before = Some(c);
        let math = |out: &mut String, m: &str| {
            out.push_str("\\ensuremath{");
            out.push_str(m);
            out.push('}');
        };
        match c {
            '\\' => out.push_str("\\textbackslash{}"),
            // A_β, x_j, (c − a)_i in prose: a one-character subscript on a one-character base
            // (or a bracket), not a literal underscore; `left_arm` and `mesh_1` stay as written.
            '_' if subscript(&out, chars.clone()) => {
                let n = chars.next().expect("peeked");
                before = Some(n);
                let sub = tex_symbol(n).map(str::to_string).unwrap_or_else(|| n.to_string());
                math(&mut out, &format!("_{{{sub}}}"));
            }
            '{' | '}' | '$' | '&' | '#' | '_' | '%' => {
                out.push('\\');
                out.push(c);
            }
            '^' => out.push_str("\\^{}"),
            '~' => out.push_str("\\~{}"),
            '-' if chars.peek().is_some_and(|n| n.is_ascii_digit()) => math(&mut out, "-"),
            '<' => math(&mut out, "<"),
            '>' => math(&mut out, ">"),
            '|' => math(&mut out, "|"),
            '"' if opens => out.push_str("``"),
            '“' => out.push_str("``"),
            '"' | '”' => out.push_str("''"),
            '‘' => out.push('`'),
            '’' | '′' => out.push('\''),
            '—' => out.push_str("---"),
            '–' => out.push_str("--"),
            '…' => out.push_str("\\ldots{}"),
            '\u{a0}' => out.push('~'),
            // A control character never reaches the document (pdflatex refuses most of them).
            c if crate::safe::needs_escape(c) && c != '\n' => {
                out.push_str(&format!("\\textbackslash{{}}u\\{{{:x}\\}}", c as u32))
            }
            c if c.is_ascii() => out.push(c),
            c => match (tex_accent(c), tex_symbol(c)) {
                (Some(accented), _) => out.push_str(accented),
                (None, Some(m)) => math(&mut out, m),
                (None, None) if ('\u{c0}'..='\u{ff}').contains(&c) => out.push(c),
                (None, None) => out.push('?'),
            },
        }
    }
    out
}

/// Whether the `_` just read (with `written` so far and `rest` after it) is a subscript of
/// one character on a base of one character or a closing bracket.
fn subscript(written: &str, mut rest: std::iter::Peekable<std::str::Chars<'_>>) -> bool {
    let mut back = written.chars().rev();
    let base = match back.next() {
        Some(')') => true,
        Some(b) if b.is_ascii_alphanumeric() => {
            !back.next().is_some_and(|p| p.is_ascii_alphanumeric() || p == '\\' || p == '_')
        }
        _ => false,
    };
    let sub = rest.next().is_some_and(|n| n.is_ascii_alphanumeric() || tex_symbol(n).is_some());
    base && sub && !rest.next().is_some_and(|n| n.is_alphanumeric() || n == '_')
}

/// Accented letters as LaTeX accents (so that our own text stays ASCII).
fn tex_accent(c: char) -> Option<&'static str> {
    Some(match c {
        'ä' => "\\\"a",
        'ö' => "\\\"o",
        'ü' => "\\\"u",
        'Ä' => "\\\"A",
        'Ö' => "\\\"O",
        'Ü' => "\\\"U",
        'é' => "\\'e",
        'è' => "\\`e",
        'á' => "\\'a",
        'à' => "\\`a",
        'í' => "\\'i",
        'ó' => "\\'o",
        'ú' => "\\'u",
        'ç' => "\\c{c}",
        'ñ' => "\\~n",
        'ß' => "\\ss{}",
        _ => return None,
    })
}

/// The LaTeX maths of the Unicode symbols the walkthrough and the reports use.
fn tex_symbol(c: char) -> Option<&'static str> {
    Some(match c {
        'α' => "\\alpha",
        'β' => "\\beta",
        'γ' => "\\gamma",
        'δ' => "\\delta",
        'ε' => "\\varepsilon",
        'κ' => "\\kappa",
        'λ' => "\\lambda",
        'μ' => "\\mu",
        'π' => "\\pi",
        'σ' => "\\sigma",
        'Σ' => "\\Sigma",
        '≥' => "\\geq",
        '≤' => "\\leq",
        '≠' => "\\neq",
        '≈' => "\\approx",
        '−' => "-",
        '±' => "\\pm",
        '·' => "\\cdot",
        '×' => "\\times",
        '÷' => "\\div",
        '←' => "\\leftarrow",
        '→' => "\\rightarrow",
        '↔' => "\\leftrightarrow",
        '⇒' => "\\Rightarrow",
        '∞' => "\\infty",
        '‖' => "\\|",
        '√' => "\\surd",
        '°' => "^\\circ",
        '²' => "^2",
        '³' => "^3",
        '✓' => "\\checkmark",
        '✗' => "\\times",
        '₀' => "_0",
        '₁' => "_1",
        '₂' => "_2",
        '₃' => "_3",
        _ => return None,
    })
}

/// The whole walkthrough as a LaTeX document (amsmath, amssymb): compiles with pdflatex.
pub fn latex(scene: &Scene, report: &CastReport, fmt: NumFmt) -> String {
    let d = doc(scene, report, fmt);
    let mut out = String::from(
        "\\documentclass{article}\n\\usepackage[T1]{fontenc}\n\\usepackage{amsmath,amssymb}\n\\usepackage[margin=2cm]{geometry}\n\\renewcommand{\\arraystretch}{1.3}\n\\begin{document}\n\\section*{Ray--triangle intersection, step by step}\n\\begin{itemize}\n",
    );
    for l in &d.header {
        out.push_str(&format!("\\item {}\n", tex_text(l)));
    }
    out.push_str("\\end{itemize}\n");
    for (k, p) in d.main.iter().enumerate() {
        tex_page(&mut out, &format!("{}", k + 1), p, d.fmt);
    }
    if !d.appendix.is_empty() {
        out.push_str("\\section*{Appendix: Cramer's rule and other conventions}\n");
        for (k, p) in d.appendix.iter().enumerate() {
            tex_page(&mut out, &format!("A{}", k + 1), p, d.fmt);
        }
    }
    out.push_str("\\end{document}\n");
    out
}

fn tex_page(out: &mut String, n: &str, p: &Page, fmt: NumFmt) {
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
            Block::Figure(lines) => {
                out.push_str(&format!("\\begin{{verbatim}}\n{}\n\\end{{verbatim}}\n\n", lines.join("\n")))
            }
            Block::Eq { latex, .. } => out.push_str(&format!("\\[\n{latex}\n\\]\n")),
            Block::Matrix { .. } => out.push_str(&format!("\\[\n{}\n\\]\n", tex_matrix(b, fmt, true))),
            Block::Holds(h) => out.push_str(&format!("\\emph{{Now:}} {}.\n\n", tex_text(h))),
            Block::Check { label, value, holds, meaning } => {
                if !in_list {
                    out.push_str("\\begin{itemize}\n");
                    in_list = true;
                }
                out.push_str(&format!(
                    "\\item[{}] {}: ${}$ --- {}\n",
                    if *holds { "$\\checkmark$" } else { "$\\times$" },
                    tex_text(label),
                    tex_num(*value, fmt),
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

/// `:export FILE` — writes the walkthrough of `report` (`.md` or `.tex`) with the numbers as
/// `fmt` shows them, atomically; refuses to overwrite unless `force` (`:export! FILE`).
/// Returns a message for the status line.
pub fn export_to_file(
    scene: &Scene,
    report: &CastReport,
    fmt: NumFmt,
    path: &str,
    force: bool,
) -> Result<String, String> {
    let p = Path::new(path);
    let ext = p.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let text = match ext.as_deref() {
        Some("md" | "markdown") => markdown(scene, report, fmt),
        Some("tex" | "latex") => latex(scene, report, fmt),
        _ => return Err(format!(":export {path}: the name must end in .md or .tex")),
    };
    crate::fsx::write_atomic(p, text.as_bytes(), force).map_err(|e| format!(":export {path}: {e}"))?;
    Ok(format!("wrote {path} ({} bytes)", text.len()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tex_text_is_ascii_and_never_fuses_dollars() {
        assert_eq!(
            tex_text("β ≥ 0·γ"),
            "\\ensuremath{\\beta} \\ensuremath{\\geq} 0\\ensuremath{\\cdot}\\ensuremath{\\gamma}"
        );
        assert_eq!(tex_text("x_j = 50% & #1 {a}"), "x\\ensuremath{_{j}} = 50\\% \\& \\#1 \\{a\\}");
        assert_eq!(
            tex_text("det(A_β), (c − a)_i"),
            "det(A\\ensuremath{_{\\beta}}), (c \\ensuremath{-} a)\\ensuremath{_{i}}"
        );
        // Names keep their underscores.
        assert_eq!(tex_text("left_arm mesh_1 a_b_c"), "left\\_arm mesh\\_1 a\\_b\\_c");
        assert_eq!(tex_text("Möller–Trumbore — “ok”"), "M\\\"oller--Trumbore --- ``ok''");
        assert_eq!(tex_text("node \"cube\" (\"x\")"), "node ``cube'' (``x'')");
        assert_eq!(tex_text("(-2, 3 - 1)"), "(\\ensuremath{-}2, 3 - 1)");
        assert_eq!(tex_text("a−b|c<d"), "a\\ensuremath{-}b\\ensuremath{|}c\\ensuremath{<}d");
        assert_eq!(tex_text("日本"), "??");
        assert!(!tex_text("−·×").contains('$'));
    }

    #[test]
    fn markdown_prose_keeps_its_punctuation_literal() {
        assert_eq!(
            md_text("x_j = det(A_j), |d|, γ < 0, [A | b], *"),
            "x\\_j = det(A\\_j), \\|d\\|, γ \\< 0, \\[A \\| b\\], \\*"
        );
    }
}
