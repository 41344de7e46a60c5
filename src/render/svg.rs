//! [`Prim`]itives as an SVG document, written as text; SVG documents stacked into one
//! ([`stack`]).

use std::fmt::Write;

use super::{Anchor, Prim, Rgb};

fn hex(c: Rgb) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// The SVG of a `width` x `height` picture of `prims`.
pub fn to_svg(width: u32, height: u32, prims: &[Prim]) -> String {
    let mut s = String::with_capacity(64 * prims.len() + 256);
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="DejaVu Sans, Verdana, sans-serif">"#
    );
    for p in prims {
        let _ = match p {
            Prim::Rect { x, y, w, h, fill } => {
                writeln!(s, r#"<rect x="{x:.1}" y="{y:.1}" width="{w:.1}" height="{h:.1}" fill="{}"/>"#, hex(*fill))
            }
            Prim::Disk { x, y, r, fill } => {
                writeln!(s, r#"<circle cx="{x:.2}" cy="{y:.2}" r="{r:.2}" fill="{}"/>"#, hex(*fill))
            }
            Prim::Ring { x, y, r, width, colour } => writeln!(
                s,
                r#"<circle cx="{x:.2}" cy="{y:.2}" r="{r:.2}" fill="none" stroke="{}" stroke-width="{width:.2}"/>"#,
                hex(*colour)
            ),
            Prim::Line { a, b, width, colour, alpha } => {
                let op = if *alpha < 1.0 { format!(r#" stroke-opacity="{alpha:.2}""#) } else { String::new() };
                writeln!(
                    s,
                    r#"<line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="{}" stroke-width="{width:.2}" stroke-linecap="round"{op}/>"#,
                    a.0,
                    a.1,
                    b.0,
                    b.1,
                    hex(*colour)
                )
            }
            Prim::Text { x, y, size, anchor, vertical, colour, text } => {
                let a = match anchor {
                    Anchor::Start => "start",
                    Anchor::Middle => "middle",
                    Anchor::End => "end",
                };
                let (rot, base) = if *vertical {
                    (format!(r#" transform="rotate(-90 {x:.1} {y:.1})""#), r#" dominant-baseline="middle""#)
                } else {
                    (String::new(), "")
                };
                writeln!(
                    s,
                    r#"<text x="{x:.1}" y="{y:.1}" font-size="{size:.1}" text-anchor="{a}" fill="{}"{rot}{base}>{}</text>"#,
                    hex(*colour),
                    esc(text)
                )
            }
        };
    }
    s.push_str("</svg>\n");
    s
}

/// One SVG document of `width` holding `parts` one under the other, each given as its height
/// and its own SVG document (from [`to_svg`] or a plot's `render_svg`): the vector picture
/// of panels stacked as their pixels are in a PNG.
pub fn stack(width: u32, parts: &[(u32, &str)]) -> String {
    let height: u32 = parts.iter().map(|p| p.0).sum();
    let mut s = String::with_capacity(parts.iter().map(|p| p.1.len() + 64).sum::<usize>() + 256);
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}">"#
    );
    let mut y = 0;
    for (h, part) in parts {
        // A nested <svg> keeps its own size and viewBox; the group moves it down.
        let _ = writeln!(s, r#"<g transform="translate(0 {y})">"#);
        s.push_str(part.trim_end());
        s.push_str("\n</g>\n");
        y += h;
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stacked_parts_sit_one_under_the_other_in_one_document() {
        let a = to_svg(40, 10, &[Prim::Rect { x: 0.0, y: 0.0, w: 40.0, h: 10.0, fill: [255, 0, 0] }]);
        let b = to_svg(40, 30, &[]);
        let s = stack(40, &[(10, &a), (30, &b)]);
        assert!(s.starts_with(r#"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="40""#), "{s}");
        assert!(s.contains(r#"<g transform="translate(0 0)">"#) && s.contains(r#"<g transform="translate(0 10)">"#));
        assert_eq!(s.matches("<svg ").count(), 3);
        assert_eq!(s.matches("</svg>").count(), 3);
        assert!(s.contains(r##"fill="#ff0000""##));
    }
}
