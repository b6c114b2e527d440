//! `Debug` text of a syntax tree with every `Span { .. }` blanked, for comparing trees whose
//! positions moved (formatting changes the layout, not the model).

pub fn without_spans(debug: &str) -> String {
    let mut out = String::new();
    let mut rest = debug;
    while let Some(i) = rest.find("Span { start: ") {
        out.push_str(&rest[..i]);
        out.push_str("Span");
        let tail = &rest[i..];
        rest = &tail[tail.find('}').expect("closing brace") + 1..];
    }
    out.push_str(rest);
    out
}
