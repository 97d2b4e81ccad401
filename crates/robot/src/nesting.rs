//! A cheap scan of XML text for its element nesting depth, run before the text goes to the XML
//! reader. The reader (RustyXML) and urdf-rs recurse once per level, so about 20,000 nested
//! elements overflow the stack and abort the process; no option of theirs bounds the depth,
//! hence this scan. It counts start tags (quoted attribute values skipped, `<.../>` not
//! counted) against end tags, and skips comments, CDATA sections, processing instructions and
//! declarations where RustyXML ends them: a processing instruction at the first `>` after a
//! `?` (not only at `?>`), a comment at the first `--` (RustyXML rejects a `--` not followed by
//! `>`). Where the two could still disagree, RustyXML stops at an error, so nothing nests
//! beyond what was counted.

/// Deepest element nesting a URDF may have. Real files nest 5 to 8 deep (robot > link >
/// visual > geometry > mesh, a few more in Gazebo plugins).
pub(crate) const MAX_DEPTH: usize = 64;

/// The 1-based line of the first start tag deeper than `limit`, if there is one. O(length).
pub(crate) fn too_deep(xml: &str, limit: usize) -> Option<usize> {
    let b = xml.as_bytes();
    let mut depth = 0usize;
    let mut i = 0;
    while let Some(offset) = b[i..].iter().position(|&c| c == b'<') {
        let start = i + offset;
        let rest = &b[start..];
        // Just past the first `end` at or after `from` (or the end of the text).
        let past = |from: usize, end: &[u8]| {
            let from = from.min(b.len());
            find(&b[from..], end).map_or(b.len(), |k| from + k + end.len())
        };
        i = if rest.starts_with(b"<!--") {
            past(start + 4, b"--")
        } else if rest.starts_with(b"<![CDATA[") {
            past(start + 9, b"]]>")
        } else if rest.starts_with(b"<?") {
            past(past(start + 2, b"?"), b">")
        } else if rest.starts_with(b"<!") || rest.starts_with(b"</") {
            if rest.starts_with(b"</") {
                depth = depth.saturating_sub(1);
            }
            past(start, b">")
        } else {
            let (end, self_closing) = tag_end(b, start + 1);
            if !self_closing {
                depth += 1;
                if depth > limit {
                    return Some(1 + b[..start].iter().filter(|&&c| c == b'\n').count());
                }
            }
            end
        };
    }
    None
}

/// Where the start tag whose name begins at `from` ends (just past its `>`, or the end of the
/// text), and whether it closes itself (`/>`). Quoted attribute values may hold `>`.
fn tag_end(b: &[u8], from: usize) -> (usize, bool) {
    let mut quote = None;
    for (k, &c) in b.iter().enumerate().skip(from) {
        match (quote, c) {
            (Some(q), _) if c == q => quote = None,
            (Some(_), _) => {}
            (None, b'"' | b'\'') => quote = Some(c),
            (None, b'>') => return (k + 1, k > from && b[k - 1] == b'/'),
            (None, _) => {}
        }
    }
    (b.len(), false)
}

/// Offset of the first `needle` in `hay`.
fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nested(n: usize) -> String {
        format!("{}{}", "<a x='>'>".repeat(n), "</a>".repeat(n))
    }

    #[test]
    fn counts_open_elements_only() {
        assert_eq!(too_deep(&nested(3), 3), None);
        assert_eq!(too_deep(&nested(4), 3), Some(1));
        // Self-closing tags, end tags, comments, CDATA, declarations and processing
        // instructions do not nest.
        let flat = format!(
            "<?xml version='1.0'?><!DOCTYPE r><r>{}</r>",
            "<b/><c></c><!-- <d><d><d> --><![CDATA[<e><e>]]>".repeat(100)
        );
        assert_eq!(too_deep(&flat, 2), None);
        assert_eq!(too_deep(&flat, 1), Some(1));
        let deep_line = "<r>\n<s>\n<t>";
        assert_eq!(too_deep(deep_line, 2), Some(3));
    }

    /// Where RustyXML ends a processing instruction or a comment early, so does the scan: the
    /// elements after it count (the first one was found by the fuzz test).
    #[test]
    fn constructs_end_where_the_reader_ends_them() {
        let deep = "<b>".repeat(10);
        for prefix in [
            "<?xml version=\"1.0\"?",
            "<?x ? y >",
            "<!-- a --",
            "<!-->--",
        ] {
            // At least 9 levels remain (the first `<b>`'s `>` may end the instruction).
            assert_eq!(too_deep(&format!("{prefix}{deep}"), 8), Some(1), "{prefix}");
        }
        assert_eq!(
            too_deep(&format!("<?xml version=\"1.0\"?>{deep}"), 10),
            None
        );
    }

    #[test]
    fn unterminated_constructs_end_the_scan() {
        for text in [
            "<a",
            "<!-- <a><a>",
            "<![CDATA[",
            "<?x",
            "<a b='>",
            "</",
            "<",
        ] {
            let start_tag = text.starts_with("<a") || text == "<";
            assert_eq!(too_deep(text, 0).is_some(), start_tag, "{text}");
        }
    }
}
