//! A small element tree of an XML file, built without recursion and with
//! its depth bounded, for the MJCF reader (whose semantics, classes and
//! nested bodies, need the whole tree).

use quick_xml::events::{BytesStart, Event};

use crate::InteropError;
use crate::import::MAX_XML_DEPTH;

/// One element: its name, its attributes in file order, its child
/// elements, and the byte where it starts (for messages).
#[derive(Debug, Clone)]
pub(crate) struct Element {
    pub name: String,
    pub attributes: Vec<(String, String)>,
    pub children: Vec<Element>,
}

impl Element {
    /// The value of attribute `key`, if given.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.attributes.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    /// The child elements named `name`.
    pub fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }

    /// The first element among this one's descendants (depth first, in
    /// file order) whose name is one of `names`, with its parent's name:
    /// what the reader refuses wherever it sits. Walked without recursion.
    pub fn find_descendant(&self, names: &[&str]) -> Option<(&Element, &str)> {
        let mut stack: Vec<&Element> = vec![self];
        while let Some(e) = stack.pop() {
            if let Some(found) = e.children.iter().find(|c| names.contains(&c.name.as_str())) {
                return Some((found, e.name.as_str()));
            }
            stack.extend(e.children.iter().rev());
        }
        None
    }

    /// How this element is named in a message: `body 'arm'`, or `body
    /// #3` (its place among its siblings of the same kind) without a name.
    pub fn label(&self, place: usize) -> String {
        match self.get("name") {
            Some(n) => format!("{} '{}'", self.name, n),
            None => format!("{} #{}", self.name, place + 1),
        }
    }
}

fn open(e: &BytesStart<'_>, origin: &str, at: u64) -> Result<Element, InteropError> {
    let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
    let mut attributes = Vec::new();
    for a in e.attributes() {
        let a = a.map_err(|err| InteropError::Parse {
            format: "MJCF file",
            origin: origin.to_owned(),
            problem: format!("at byte {at}: <{name}>: {err}"),
        })?;
        let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
        let value = a.unescape_value().map_err(|err| InteropError::Parse {
            format: "MJCF file",
            origin: origin.to_owned(),
            problem: format!("at byte {at}: <{name} {key}>: {err}"),
        })?;
        if attributes.iter().any(|(k, _): &(String, String)| *k == key) {
            return Err(InteropError::Parse {
                format: "MJCF file",
                origin: origin.to_owned(),
                problem: format!("at byte {at}: <{name}> has the attribute '{key}' twice"),
            });
        }
        attributes.push((key, value.into_owned()));
    }
    Ok(Element { name, attributes, children: Vec::new() })
}

/// The root element of `text`, with its subtree (comments, text and
/// processing instructions dropped). Nesting deeper than
/// [`MAX_XML_DEPTH`] is refused.
pub(crate) fn parse(text: &str, origin: &str) -> Result<Element, InteropError> {
    let mut reader = quick_xml::Reader::from_str(text);
    reader.config_mut().check_end_names = true;
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    let parse_error =
        |problem: String| InteropError::Parse { format: "MJCF file", origin: origin.to_owned(), problem };
    loop {
        let at = reader.buffer_position();
        let event = reader.read_event().map_err(|e| parse_error(format!("at byte {at}: {e}")))?;
        match event {
            Event::Start(e) | Event::Empty(e) if root.is_some() => {
                let _ = e;
                return Err(parse_error(format!("at byte {at}: a second root element")));
            }
            Event::Start(e) => {
                if stack.len() >= MAX_XML_DEPTH {
                    return Err(parse_error(format!(
                        "at byte {at}: elements nested more than {MAX_XML_DEPTH} deep"
                    )));
                }
                stack.push(open(&e, origin, at)?);
            }
            Event::Empty(e) => {
                let element = open(&e, origin, at)?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(element),
                    None => root = Some(element),
                }
            }
            Event::End(_) => {
                let Some(element) = stack.pop() else {
                    return Err(parse_error(format!("at byte {at}: an end tag with no start")));
                };
                match stack.last_mut() {
                    Some(parent) => parent.children.push(element),
                    None => root = Some(element),
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if let Some(open) = stack.last() {
        return Err(parse_error(format!("<{}> is not closed", open.name)));
    }
    root.ok_or_else(|| parse_error("no root element".into()))
}

/// The name of the root element of `text`, if it has one: how `quadcog
/// import` tells MJCF (`mujoco`) from URDF (`robot`).
pub fn root_element(text: &str) -> Option<String> {
    let mut reader = quick_xml::Reader::from_str(text);
    loop {
        match reader.read_event().ok()? {
            Event::Start(e) | Event::Empty(e) => {
                return Some(String::from_utf8_lossy(e.name().as_ref()).into_owned());
            }
            Event::Eof => return None,
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tree_with_its_attributes_and_bounded_depth() {
        let root =
            parse("<?xml version='1.0'?><a x='1'><!-- c --><b y='&lt;'/><c><d/></c></a>", "t").unwrap();
        assert_eq!(root.name, "a");
        assert_eq!(root.get("x"), Some("1"));
        assert_eq!(root.children.len(), 2);
        assert_eq!(root.children[0].get("y"), Some("<"));
        assert_eq!(root.children[1].children[0].name, "d");
        let deep = "<a>".repeat(MAX_XML_DEPTH + 1) + &"</a>".repeat(MAX_XML_DEPTH + 1);
        assert!(parse(&deep, "t").unwrap_err().to_string().contains("nested more than"));
        let twice = parse("<a x='1' x='2'/>", "t").unwrap_err().to_string();
        assert!(twice.contains("<a>") && twice.contains("at byte"), "{twice}");
        assert!(parse("<a><b></a>", "t").is_err());
        assert_eq!(root_element("<!-- c --><mujoco/>").as_deref(), Some("mujoco"));
    }
}
