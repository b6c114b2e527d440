//! The formatter behind `meshc fmt` and the language server's formatting.
//!
//! In: a [`Source`] that parses. Out: the same model in the one canonical layout, or the syntax
//! diagnostics when the text does not parse (nothing is formatted then). The layout:
//!
//! * one statement per line, tokens separated by one space, points as `(x, y)`, numbers and
//!   names exactly as written; constraint terms as `2 top - left`;
//! * a run of vertices, curves, or one-line surfaces or volumes with no blank line between them
//!   is aligned: each name is padded to the longest name of the run;
//! * a surface or volume is a block (`{`, one item per line indented four spaces, `}`), unless
//!   it was written on one line without comments and fits in [`WIDTH`] columns;
//! * a `loop`, `hole`, `corners` or `surfaces` list keeps the line breaks it was written with
//!   (continuation lines align under its first name) and wraps where a line would pass
//!   [`WIDTH`];
//! * comments are kept: a comment on a line of its own stays on a line of its own before the
//!   code that followed it, a comment after code stays after that code's line (two spaces
//!   before the `#`); blank lines between statements and between items are kept (runs of them
//!   become one); the file ends with one line feed.
//!
//! Formatting is idempotent, and the formatted text parses to the same syntax tree apart from
//! spans (`tests/fmt.rs` checks both on every example and fixture).

use super::ast::*;
use crate::diagnostic::Diagnostic;
use crate::source::{Source, Span};

/// Lines are wrapped (where the layout allows) before they pass this many columns.
pub const WIDTH: usize = 100;

/// Format a whole file, or return its syntax errors.
pub fn format(source: &Source) -> Result<String, Vec<Diagnostic>> {
    let ast = super::parse(source)?;
    Ok(Formatter::new(&source.text).run(&ast))
}

/// One line of output before comments are placed.
struct Line {
    text: String,
    /// Where its first token is in the source: comments are placed relative to it.
    start: usize,
    /// Indentation of the line, and of own-line comments placed before it.
    indent: usize,
    comment_indent: usize,
    /// Whether a blank line written before it is kept (statements, items, not continuations).
    may_blank: bool,
    /// A block header (`... {`): no blank line directly after it.
    opens_block: bool,
}

struct Comment {
    start: usize,
    text: String,
    own_line: bool,
}

struct Formatter<'t> {
    text: &'t str,
    lines: Vec<Line>,
}

/// How one statement is laid out, decided before alignment.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Vertex,
    Curve,
    OneLineSurface,
    OneLineVolume,
    Other,
}

impl<'t> Formatter<'t> {
    fn new(text: &'t str) -> Self {
        Formatter {
            text,
            lines: Vec::new(),
        }
    }

    fn run(mut self, ast: &Ast) -> String {
        let kinds: Vec<Kind> = ast.statements.iter().map(|s| self.kind(s)).collect();
        let pads = self.alignment(ast, &kinds);
        for ((statement, kind), pad) in ast.statements.iter().zip(&kinds).zip(pads) {
            self.statement(statement, *kind, pad);
        }
        self.place_comments()
    }

    fn kind(&self, statement: &Statement) -> Kind {
        let one_line = |span: Span| {
            let written = &self.text[span.range()];
            !written.contains('\n') && !written.contains('#')
        };
        match statement {
            Statement::Vertex(_) => Kind::Vertex,
            Statement::Curve(_) => Kind::Curve,
            Statement::Surface(s) if one_line(s.span) && surface_one_line(s, 0).len() <= WIDTH => {
                Kind::OneLineSurface
            }
            Statement::Volume(v) if one_line(v.span) && volume_one_line(v, 0).len() <= WIDTH => {
                Kind::OneLineVolume
            }
            _ => Kind::Other,
        }
    }

    /// The width each statement's name is padded to: the longest name in its run of
    /// statements of the same kind with no blank line between them.
    fn alignment(&self, ast: &Ast, kinds: &[Kind]) -> Vec<usize> {
        let mut pads = vec![0; ast.statements.len()];
        let mut i = 0;
        while i < ast.statements.len() {
            let mut j = i + 1;
            while j < ast.statements.len()
                && kinds[j] == kinds[i]
                && kinds[i] != Kind::Other
                && !has_blank_line(
                    &self.text
                        [ast.statements[j - 1].span().end()..ast.statements[j].span().start()],
                )
            {
                j += 1;
            }
            let width = ast.statements[i..j]
                .iter()
                .map(|s| name_of(s).map_or(0, |n| n.chars().count()))
                .max()
                .unwrap_or(0);
            pads[i..j].fill(width);
            i = j;
        }
        pads
    }

    fn push(&mut self, text: String, start: usize, indent: usize, may_blank: bool) {
        self.lines.push(Line {
            text,
            start,
            indent,
            comment_indent: indent,
            may_blank,
            opens_block: false,
        });
    }

    fn statement(&mut self, statement: &Statement, kind: Kind, pad: usize) {
        let start = statement.span().start();
        let text = match statement {
            Statement::DefaultSize { size, .. } => format!("default size {}", size.text),
            Statement::DefaultScheme { scheme, .. } => {
                format!("default scheme {}", scheme.as_str())
            }
            Statement::Vertex(v) => format!(
                "vertex {} {}",
                padded(&v.name.name, pad),
                point(&v.position)
            ),
            Statement::Curve(c) => curve(c, pad),
            Statement::Constrain(c) => constrain(c),
            Statement::Surface(s) if kind == Kind::OneLineSurface => surface_one_line(s, pad),
            Statement::Volume(v) if kind == Kind::OneLineVolume => volume_one_line(v, pad),
            Statement::Surface(s) => return self.surface_block(s),
            Statement::Volume(v) => return self.volume_block(v),
        };
        self.push(text, start, 0, true);
    }

    fn open_block(&mut self, header: String, start: usize) {
        self.push(header, start, 0, true);
        if let Some(last) = self.lines.last_mut() {
            last.opens_block = true;
        }
    }

    fn close_block(&mut self, span: Span) {
        self.push("}".to_string(), span.end().saturating_sub(1), 0, false);
        if let Some(last) = self.lines.last_mut() {
            last.comment_indent = 4;
        }
    }

    fn surface_block(&mut self, s: &SurfaceDecl) {
        self.open_block(format!("{} {{", surface_header(s, 0)), s.span.start());
        for item in &s.items {
            match item {
                SurfaceItem::Loop { curves, span } | SurfaceItem::Hole { curves, span } => {
                    let keyword = if matches!(item, SurfaceItem::Loop { .. }) {
                        "loop"
                    } else {
                        "hole"
                    };
                    let words: Vec<(String, Span)> =
                        curves.iter().map(|r| (curve_ref(r), r.span)).collect();
                    self.list(keyword, span.start(), &words);
                }
                SurfaceItem::Corners { vertices, span } => {
                    let words: Vec<(String, Span)> = vertices
                        .iter()
                        .map(|v| (v.name.to_string(), v.span))
                        .collect();
                    self.list("corners", span.start(), &words);
                }
                SurfaceItem::Angle {
                    vertex,
                    degrees,
                    span,
                } => self.push(
                    format!("angle {} {}", vertex.name, degrees.text),
                    span.start(),
                    4,
                    true,
                ),
            }
        }
        self.close_block(s.span);
    }

    fn volume_block(&mut self, v: &VolumeDecl) {
        self.open_block(format!("{} {{", volume_header(v, 0)), v.span.start());
        let words: Vec<(String, Span)> = v
            .surfaces
            .iter()
            .map(|s| (s.name.to_string(), s.span))
            .collect();
        // The item starts at its `surfaces` keyword: the first token after the header.
        let item_start = self.text[..v.surfaces.first().map_or(v.span.end(), |s| s.span.start())]
            .rfind("surfaces")
            .unwrap_or(v.span.start());
        self.list("surfaces", item_start, &words);
        self.close_block(v.span);
    }

    /// An item made of a keyword and a list of names, on as many lines as it was written
    /// (continuations aligned after the keyword), wrapped before [`WIDTH`].
    fn list(&mut self, keyword: &str, start: usize, words: &[(String, Span)]) {
        let indent = 4;
        let continuation = indent + keyword.len() + 1;
        let mut text = keyword.to_string();
        let mut line_start = start;
        let mut first_line = true;
        let mut on_line = 0;
        for (k, (word, span)) in words.iter().enumerate() {
            let broken_here = k > 0 && self.text[words[k - 1].1.end()..span.start()].contains('\n');
            let column = if first_line { indent } else { continuation };
            let too_wide =
                on_line > 0 && column + text.chars().count() + 1 + word.chars().count() > WIDTH;
            if broken_here || too_wide {
                self.push(text, line_start, column, first_line);
                first_line = false;
                text = String::new();
                line_start = span.start();
                on_line = 0;
            }
            if !text.is_empty() {
                text.push(' ');
            }
            text.push_str(word);
            on_line += 1;
        }
        let column = if first_line { indent } else { continuation };
        self.push(text, line_start, column, first_line);
    }

    /// Put every comment where it belongs among the lines, and join them.
    fn place_comments(self) -> String {
        let source = self.text;
        let comments = comments(source);
        let lines = self.lines;
        // before[i]: comments on lines of their own before line i (i == lines.len(): at the end)
        let mut before: Vec<Vec<&Comment>> = (0..=lines.len()).map(|_| Vec::new()).collect();
        let mut trailing: Vec<Option<&Comment>> = (0..lines.len()).map(|_| None).collect();
        for c in &comments {
            let after = lines.partition_point(|l| l.start < c.start);
            if c.own_line || after == 0 {
                before[after].push(c);
            } else {
                // A second comment after the same line's code goes on a line of its own before it.
                if let Some(previous) = trailing[after - 1].replace(c) {
                    before[after - 1].push(previous);
                }
            }
        }
        let mut out = String::new();
        let mut first = true;
        let mut after_header = false;
        let mut emit = |out: &mut String,
                        text: &str,
                        start: usize,
                        indent: usize,
                        may_blank: bool,
                        header: bool| {
            if !first && !after_header && may_blank && blank_before(source, start) {
                out.push('\n');
            }
            first = false;
            after_header = header;
            out.push_str(&" ".repeat(indent));
            out.push_str(text);
            out.push('\n');
        };
        for (i, line) in lines.iter().enumerate() {
            before[i].sort_by_key(|c| c.start);
            for c in &before[i] {
                emit(&mut out, &c.text, c.start, line.comment_indent, true, false);
            }
            let text = match trailing[i] {
                Some(c) => format!("{}  {}", line.text, c.text),
                None => line.text.clone(),
            };
            emit(
                &mut out,
                &text,
                line.start,
                line.indent,
                line.may_blank,
                line.opens_block,
            );
        }
        for c in &before[lines.len()] {
            emit(&mut out, &c.text, c.start, 0, true, false);
        }
        out
    }
}

fn name_of(statement: &Statement) -> Option<&str> {
    match statement {
        Statement::Vertex(v) => Some(&v.name.name),
        Statement::Curve(c) => Some(&c.name.name),
        Statement::Surface(s) => Some(&s.name.name),
        Statement::Volume(v) => Some(&v.name.name),
        _ => None,
    }
}

fn padded(name: &str, width: usize) -> String {
    let fill = width.saturating_sub(name.chars().count());
    format!("{name}{}", " ".repeat(fill))
}

fn point(p: &Point) -> String {
    let coords: Vec<&str> = p.coords.iter().map(|n| n.text.as_str()).collect();
    format!("({})", coords.join(", "))
}

fn curve(c: &CurveDecl, pad: usize) -> String {
    let mut parts = vec!["curve".to_string(), c.name.name.to_string()];
    if let Some((from, to)) = &c.ends {
        parts.push(format!("{} -> {}", from.name, to.name));
        match &c.shape {
            CurveShape::Line => {}
            CurveShape::Arc(round) | CurveShape::Circle(round) => {
                let RoundShape {
                    center,
                    sense,
                    normal,
                    ..
                } = &**round;
                let word = if matches!(c.shape, CurveShape::Arc(_)) {
                    "arc"
                } else {
                    "circle"
                };
                parts.push(format!("{word} center {}", point(center)));
                if let Some((s, _)) = sense {
                    parts.push(match s {
                        Sense::Ccw => "ccw".to_string(),
                        Sense::Cw => "cw".to_string(),
                    });
                }
                if let Some(n) = normal {
                    parts.push(format!("normal {}", point(n)));
                }
            }
            CurveShape::Via(via) => {
                let ps: Vec<String> = via.points.iter().map(point).collect();
                parts.push(format!("via {}", ps.join(" ")));
            }
        }
    }
    for a in &c.attrs {
        parts.push(match &a.kind {
            CurveAttrKind::Soft(n) => format!("soft {}", n.text),
            CurveAttrKind::Hard(n) => format!("hard {}", n.text),
            CurveAttrKind::Size(n) => format!("size {}", n.text),
            CurveAttrKind::Even => "even".to_string(),
            CurveAttrKind::Min(n) => format!("min {}", n.text),
            CurveAttrKind::Max(n) => format!("max {}", n.text),
        });
    }
    if parts.len() > 2 {
        parts[1] = padded(&parts[1], pad);
    }
    parts.join(" ")
}

fn constrain(c: &ConstrainDecl) -> String {
    let mut out = "constrain".to_string();
    sum(&mut out, &c.lhs);
    match c.relation {
        Relation::Even => out.push_str(" even"),
        r => {
            out.push_str(match r {
                Relation::Eq => " =",
                Relation::Le => " <=",
                _ => " >=",
            });
            sum(&mut out, &c.rhs);
        }
    }
    out
}

/// ` 2 top - left + 3`: signs between terms, the first term's sign against it.
fn sum(out: &mut String, terms: &[Term]) {
    for (k, t) in terms.iter().enumerate() {
        let negative = t.coefficient < 0;
        out.push(' ');
        match (k, negative) {
            (0, true) => out.push('-'),
            (0, false) => {}
            (_, true) => out.push_str("- "),
            (_, false) => out.push_str("+ "),
        }
        let magnitude = t.coefficient.unsigned_abs();
        match &t.curve {
            Some(name) if magnitude == 1 => out.push_str(&name.name),
            Some(name) => out.push_str(&format!("{magnitude} {}", name.name)),
            None => out.push_str(&magnitude.to_string()),
        }
    }
}

fn curve_ref(r: &CurveRef) -> String {
    if r.reversed {
        format!("-{}", r.name.name)
    } else {
        r.name.name.to_string()
    }
}

fn surface_header(s: &SurfaceDecl, pad: usize) -> String {
    match &s.scheme {
        Some((scheme, _)) => format!("surface {} {}", padded(&s.name.name, pad), scheme.as_str()),
        None => format!("surface {}", s.name.name),
    }
}

fn item_text(item: &SurfaceItem) -> String {
    let names = |keyword: &str, words: Vec<String>| format!("{keyword} {}", words.join(" "));
    match item {
        SurfaceItem::Loop { curves, .. } => names("loop", curves.iter().map(curve_ref).collect()),
        SurfaceItem::Hole { curves, .. } => names("hole", curves.iter().map(curve_ref).collect()),
        SurfaceItem::Corners { vertices, .. } => names(
            "corners",
            vertices.iter().map(|v| v.name.to_string()).collect(),
        ),
        SurfaceItem::Angle {
            vertex, degrees, ..
        } => format!("angle {} {}", vertex.name, degrees.text),
    }
}

fn surface_one_line(s: &SurfaceDecl, pad: usize) -> String {
    let header = match &s.scheme {
        Some(_) => surface_header(s, pad),
        None => format!("surface {}", padded(&s.name.name, pad)),
    };
    if s.items.is_empty() {
        return format!("{header} {{}}");
    }
    let items: Vec<String> = s.items.iter().map(item_text).collect();
    format!("{header} {{ {} }}", items.join(" "))
}

fn volume_header(v: &VolumeDecl, pad: usize) -> String {
    let hexable = if v.hexable.is_some() { " hexable" } else { "" };
    format!("volume {}{hexable}", padded(&v.name.name, pad))
}

fn volume_one_line(v: &VolumeDecl, pad: usize) -> String {
    let names: Vec<&str> = v.surfaces.iter().map(|s| s.name.as_str()).collect();
    format!(
        "{} {{ surfaces {} }}",
        volume_header(v, pad),
        names.join(" ")
    )
}

/// Every comment of the text (a `#` can only start one: no token contains it).
fn comments(text: &str) -> Vec<Comment> {
    let mut out = Vec::new();
    let mut pos = 0;
    while let Some(i) = text[pos..].find('#') {
        let start = pos + i;
        let end = text[start..].find('\n').map_or(text.len(), |j| start + j);
        let line_start = text[..start].rfind('\n').map_or(0, |j| j + 1);
        out.push(Comment {
            start,
            text: text[start..end].trim_end().to_string(),
            own_line: text[line_start..start]
                .trim_start_matches('\u{feff}')
                .chars()
                .all(char::is_whitespace),
        });
        pos = end;
    }
    out
}

/// True if a blank line comes right before `at` (after the previous token or comment).
fn blank_before(text: &str, at: usize) -> bool {
    let before = &text[..at];
    let gap = &before[before.trim_end().len()..];
    gap.matches('\n').count() >= 2
}

/// True if the text holds a line with nothing but blanks (between two statements).
fn has_blank_line(gap: &str) -> bool {
    let mut lines = gap.split('\n');
    lines.next();
    let mut rest: Vec<&str> = lines.collect();
    rest.pop();
    rest.iter().any(|l| l.trim().is_empty())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fmt(text: &str) -> String {
        format(&Source::new("t.mesh", text)).expect("parses")
    }

    #[test]
    fn aligns_runs_and_keeps_comments_where_they_were() {
        let text = "# head\n\nvertex a (0,0)\nvertex long_name (1 , 2)  # right\n\n\ncurve c a->long_name hard 2\ncurve dd long_name -> a\n";
        assert_eq!(
            fmt(text),
            "# head\n\nvertex a         (0, 0)\nvertex long_name (1, 2)  # right\n\ncurve c  a -> long_name hard 2\ncurve dd long_name -> a\n"
        );
    }

    #[test]
    fn blocks_keep_their_line_breaks_and_one_line_surfaces_stay_one_line() {
        let text = "surface s map {\n  # outer\n  loop a b   # first\n     c -d\n  corners x y\n\n  angle x 90\n}\nsurface t map { loop a b c d }\nsurface uu pave {loop a b c d}\n";
        assert_eq!(
            fmt(text),
            "surface s map {\n    # outer\n    loop a b  # first\n         c -d\n    corners x y\n\n    angle x 90\n}\nsurface t  map { loop a b c d }\nsurface uu pave { loop a b c d }\n"
        );
    }

    #[test]
    fn constraints_and_shapes_are_written_one_way() {
        let text = "constrain -  x + 2 y-1 z = - 3\nconstrain a+b even\ncurve r e -> e circle center (0, 0) normal (0, 0, 1) cw size 0.5\ncurve w a -> b via (1,2)(3,4) even min 2 max 40\ncurve free soft 3\n";
        assert_eq!(
            fmt(text),
            "constrain -x + 2 y - z = -3\nconstrain a + b even\ncurve r    e -> e circle center (0, 0) cw normal (0, 0, 1) size 0.5\ncurve w    a -> b via (1, 2) (3, 4) even min 2 max 40\ncurve free soft 3\n"
        );
    }

    #[test]
    fn long_lists_wrap_and_a_comment_inside_a_statement_moves_before_it() {
        let names: Vec<String> = (0..30).map(|i| format!("curve_{i:02}")).collect();
        let text = format!(
            "surface s map {{ loop {} }}\ncurve c a # from\n  -> b\n",
            names.join(" ")
        );
        let out = fmt(&text);
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(lines[0], "surface s map {");
        assert!(lines[1].starts_with("    loop curve_00 curve_01"), "{out}");
        assert!(lines.iter().all(|l| l.chars().count() <= WIDTH), "{out}");
        assert!(lines[2].starts_with("         curve_"), "{out}");
        assert_eq!(lines[lines.len() - 1], "curve c a -> b  # from");
        assert_eq!(fmt(&out), out, "idempotent");
    }

    #[test]
    fn syntax_errors_are_returned_not_formatted() {
        let errors = format(&Source::new("t.mesh", "curve c a -> \n")).unwrap_err();
        assert!(!errors.is_empty());
        assert_eq!(fmt(""), "");
        assert_eq!(fmt("# only\n\n\n# two"), "# only\n\n# two\n");
    }
}
