//! A small test-only reader of `.mesh` text, so model tests can be written as text with real
//! spans before the real parser lands. It accepts only well-formed input and panics otherwise.
//! (To be replaced by `crate::syntax::parse`.)

use crate::source::Span;
use crate::syntax::ast::*;

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Word(String),
    Num(String),
    Punct(&'static str),
}

fn lex(text: &str) -> Vec<(Tok, Span)> {
    let b = text.as_bytes();
    let mut i = 0;
    let mut out = Vec::new();
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_whitespace() {
            i += 1;
        } else if c == b'#' {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let s = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            out.push((Tok::Word(text[s..i].to_string()), Span::new(s, i)));
        } else if c.is_ascii_digit() || c == b'.' {
            let s = i;
            while i < b.len()
                && (b[i].is_ascii_digit()
                    || b[i] == b'.'
                    || b[i] == b'e'
                    || b[i] == b'E'
                    || ((b[i] == b'-' || b[i] == b'+') && (b[i - 1] == b'e' || b[i - 1] == b'E')))
            {
                i += 1;
            }
            out.push((Tok::Num(text[s..i].to_string()), Span::new(s, i)));
        } else {
            let two = text.get(i..i + 2).unwrap_or("");
            let p: &'static str = match two {
                "->" => "->",
                "<=" => "<=",
                ">=" => ">=",
                _ => match c {
                    b'(' => "(",
                    b')' => ")",
                    b',' => ",",
                    b'{' => "{",
                    b'}' => "}",
                    b'-' => "-",
                    b'+' => "+",
                    b'=' => "=",
                    _ => panic!("unexpected character at {i}"),
                },
            };
            out.push((Tok::Punct(p), Span::new(i, i + p.len())));
            i += p.len();
        }
    }
    out
}

const STATEMENT: &[&str] = &[
    "vertex",
    "curve",
    "surface",
    "volume",
    "constrain",
    "default",
];
const ITEM: &[&str] = &["loop", "hole", "corners", "angle", "surfaces"];

struct P {
    toks: Vec<(Tok, Span)>,
    at: usize,
}

impl P {
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.at).map(|t| &t.0)
    }
    fn peek_word(&self) -> Option<&str> {
        match self.peek() {
            Some(Tok::Word(w)) => Some(w),
            _ => None,
        }
    }
    fn last_end(&self) -> usize {
        self.toks[self.at - 1].1.end
    }
    fn span(&self) -> Span {
        self.toks[self.at].1
    }
    fn word(&mut self) -> Ident {
        let (t, s) = self.toks[self.at].clone();
        self.at += 1;
        match t {
            Tok::Word(w) => Ident { name: w, span: s },
            t => panic!("expected a word, got {t:?}"),
        }
    }
    fn expect(&mut self, p: &str) -> Span {
        let (t, s) = self.toks[self.at].clone();
        assert_eq!(
            t,
            Tok::Punct(match p {
                "(" => "(",
                ")" => ")",
                "," => ",",
                "{" => "{",
                "}" => "}",
                "->" => "->",
                _ => panic!("{p}"),
            })
        );
        self.at += 1;
        s
    }
    fn eat(&mut self, p: &str) -> Option<Span> {
        match self.peek() {
            Some(Tok::Punct(q)) if *q == p => {
                self.at += 1;
                Some(self.toks[self.at - 1].1)
            }
            _ => None,
        }
    }
    fn number(&mut self) -> Number {
        let start = self.span().start;
        let neg = self.eat("-").is_some();
        let (t, s) = self.toks[self.at].clone();
        self.at += 1;
        let Tok::Num(text) = t else {
            panic!("expected a number, got {t:?}")
        };
        let text = if neg { format!("-{text}") } else { text };
        Number {
            value: text.parse().expect("number"),
            text,
            span: Span::new(start, s.end),
        }
    }
    fn point(&mut self) -> Point {
        let s = self.expect("(");
        let mut coords = vec![self.number()];
        while self.eat(",").is_some() {
            coords.push(self.number());
        }
        let e = self.expect(")");
        Point {
            coords,
            span: s.to(e),
        }
    }
    fn scheme(&mut self) -> Option<(Scheme, Span)> {
        let sc = match self.peek_word()? {
            "map" => Scheme::Map,
            "submap" => Scheme::Submap,
            "triangle" => Scheme::Triangle,
            "pave" => Scheme::Pave,
            "auto" => Scheme::Auto,
            _ => return None,
        };
        let s = self.span();
        self.at += 1;
        Some((sc, s))
    }
    fn names(&mut self) -> Vec<Ident> {
        let mut out = Vec::new();
        while let Some(w) = self.peek_word() {
            if ITEM.contains(&w) || STATEMENT.contains(&w) {
                break;
            }
            out.push(self.word());
        }
        out
    }
    fn refs(&mut self) -> Vec<CurveRef> {
        let mut out = Vec::new();
        loop {
            let start = self.span().start;
            let reversed = self.eat("-").is_some();
            match self.peek_word() {
                Some(w) if !ITEM.contains(&w) => {
                    let name = self.word();
                    out.push(CurveRef {
                        span: Span::new(start, name.span.end),
                        name,
                        reversed,
                    });
                }
                _ => return out,
            }
        }
    }
    fn sense(&mut self) -> Option<(Sense, Span)> {
        let s = match self.peek_word()? {
            "ccw" => Sense::Ccw,
            "cw" => Sense::Cw,
            _ => return None,
        };
        let sp = self.span();
        self.at += 1;
        Some((s, sp))
    }
    fn terms(&mut self) -> Vec<Term> {
        let mut out = Vec::new();
        loop {
            let Some(start) = self.toks.get(self.at).map(|t| t.1.start) else {
                return out;
            };
            let mut sign = 1;
            if self.eat("-").is_some() {
                sign = -1;
            } else if self.eat("+").is_some() {
            } else if !out.is_empty() {
                return out;
            }
            let mut coefficient = 1i64;
            let mut had_number = false;
            if let Some(Tok::Num(n)) = self.peek() {
                coefficient = n.parse().expect("integer");
                had_number = true;
                self.at += 1;
            }
            let curve = match self.peek_word() {
                Some(w) if w != "even" && !STATEMENT.contains(&w) => Some(self.word()),
                _ => None,
            };
            assert!(had_number || curve.is_some());
            out.push(Term {
                coefficient: sign * coefficient,
                curve,
                span: Span::new(start, self.last_end()),
            });
        }
    }
}

pub fn parse(text: &str) -> Ast {
    let mut p = P {
        toks: lex(text),
        at: 0,
    };
    let mut statements = Vec::new();
    while p.at < p.toks.len() {
        let kw = p.word();
        let start = kw.span.start;
        let st = match kw.name.as_str() {
            "default" => {
                let what = p.word();
                if what.name == "size" {
                    let size = p.number();
                    Statement::DefaultSize {
                        size,
                        span: Span::new(start, p.last_end()),
                    }
                } else {
                    let (scheme, scheme_span) = p.scheme().expect("scheme");
                    Statement::DefaultScheme {
                        scheme,
                        scheme_span,
                        span: Span::new(start, p.last_end()),
                    }
                }
            }
            "vertex" => {
                let name = p.word();
                let position = p.point();
                Statement::Vertex(VertexDecl {
                    name,
                    position,
                    span: Span::new(start, p.last_end()),
                })
            }
            "curve" => {
                let name = p.word();
                let attr_words = ["soft", "hard", "size", "even", "min", "max"];
                let mut ends = None;
                let mut shape = CurveShape::Line;
                if matches!(p.peek_word(), Some(w) if !attr_words.contains(&w) && !STATEMENT.contains(&w))
                {
                    let a = p.word();
                    p.expect("->");
                    let b = p.word();
                    ends = Some((a, b));
                    match p.peek_word() {
                        Some("arc") | Some("circle") => {
                            let s = p.span().start;
                            let is_arc = p.word().name == "arc";
                            assert_eq!(p.word().name, "center");
                            let center = p.point();
                            let sense = p.sense();
                            let normal = if p.peek_word() == Some("normal") {
                                p.at += 1;
                                Some(p.point())
                            } else {
                                None
                            };
                            let span = Span::new(s, p.last_end());
                            shape = if is_arc {
                                CurveShape::Arc {
                                    center,
                                    sense,
                                    normal,
                                    span,
                                }
                            } else {
                                CurveShape::Circle {
                                    center,
                                    sense,
                                    normal,
                                    span,
                                }
                            };
                        }
                        Some("via") => {
                            let s = p.span().start;
                            p.at += 1;
                            let mut points = Vec::new();
                            while p.peek() == Some(&Tok::Punct("(")) {
                                points.push(p.point());
                            }
                            shape = CurveShape::Via {
                                points,
                                span: Span::new(s, p.last_end()),
                            };
                        }
                        _ => {}
                    }
                }
                let mut attrs = Vec::new();
                while let Some(w) = p.peek_word() {
                    if !attr_words.contains(&w) {
                        break;
                    }
                    let k = p.word();
                    let kind = match k.name.as_str() {
                        "soft" => CurveAttrKind::Soft(p.number()),
                        "hard" => CurveAttrKind::Hard(p.number()),
                        "size" => CurveAttrKind::Size(p.number()),
                        "min" => CurveAttrKind::Min(p.number()),
                        "max" => CurveAttrKind::Max(p.number()),
                        _ => CurveAttrKind::Even,
                    };
                    attrs.push(CurveAttr {
                        kind,
                        span: Span::new(k.span.start, p.last_end()),
                    });
                }
                Statement::Curve(CurveDecl {
                    name,
                    ends,
                    shape,
                    attrs,
                    span: Span::new(start, p.last_end()),
                })
            }
            "surface" => {
                let name = p.word();
                let scheme = p.scheme();
                p.expect("{");
                let mut items = Vec::new();
                while p.eat("}").is_none() {
                    let k = p.word();
                    let s = k.span.start;
                    let item = match k.name.as_str() {
                        "loop" => SurfaceItem::Loop {
                            curves: p.refs(),
                            span: Span::new(s, p.last_end()),
                        },
                        "hole" => SurfaceItem::Hole {
                            curves: p.refs(),
                            span: Span::new(s, p.last_end()),
                        },
                        "corners" => SurfaceItem::Corners {
                            vertices: p.names(),
                            span: Span::new(s, p.last_end()),
                        },
                        "angle" => {
                            let vertex = p.word();
                            let degrees = p.number();
                            SurfaceItem::Angle {
                                vertex,
                                degrees,
                                span: Span::new(s, p.last_end()),
                            }
                        }
                        other => panic!("unknown item {other}"),
                    };
                    items.push(item);
                }
                Statement::Surface(SurfaceDecl {
                    name,
                    scheme,
                    items,
                    span: Span::new(start, p.last_end()),
                })
            }
            "volume" => {
                let name = p.word();
                let hexable = if p.peek_word() == Some("hexable") {
                    let s = p.span();
                    p.at += 1;
                    Some(s)
                } else {
                    None
                };
                p.expect("{");
                assert_eq!(p.word().name, "surfaces");
                let surfaces = p.names();
                p.expect("}");
                Statement::Volume(VolumeDecl {
                    name,
                    hexable,
                    surfaces,
                    span: Span::new(start, p.last_end()),
                })
            }
            "constrain" => {
                let lhs = p.terms();
                let rs = p.span();
                let (relation, rhs) = if p.peek_word() == Some("even") {
                    p.at += 1;
                    (Relation::Even, vec![])
                } else {
                    let r = if p.eat("=").is_some() {
                        Relation::Eq
                    } else if p.eat("<=").is_some() {
                        Relation::Le
                    } else {
                        p.eat(">=").expect("relation");
                        Relation::Ge
                    };
                    (r, p.terms())
                };
                Statement::Constrain(ConstrainDecl {
                    lhs,
                    relation,
                    relation_span: rs,
                    rhs,
                    span: Span::new(start, p.last_end()),
                })
            }
            other => panic!("unknown statement {other}"),
        };
        statements.push(st);
    }
    Ast { statements }
}
