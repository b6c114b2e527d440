//! [`Name`]: a name as written (a vertex, curve, surface or volume, a literal's text), in 16
//! bytes.
//!
//! In: any `&str`. Out: the same text back as a `&str` (`Deref`), compared, ordered and hashed
//! exactly as that `&str`. Up to [`Name::INLINE`] bytes are stored in place, so a generated
//! model's names (`h12_345`) cost no allocation; a longer name is one boxed copy. The syntax
//! tree holds about eight names per curve and the model one more, so the 8 bytes this saves
//! against a 24-byte inline string are about 7 MB on a 100,000-curve file (issue 27).

use std::borrow::Borrow;
use std::fmt;
use std::hash::{Hash, Hasher};
use std::ops::Deref;

#[derive(Clone, PartialEq, Eq, Default)]
pub struct Name(Repr);

/// Which one a text gets depends only on its length, so equal texts are equal `Repr`s.
#[derive(Clone, PartialEq, Eq)]
enum Repr {
    /// `bytes[..len]` is a whole `&str`, copied (so valid UTF-8); the rest are zeros.
    Inline {
        len: u8,
        bytes: [u8; Name::INLINE],
    },
    Heap(Box<Box<str>>),
}

const _: () = assert!(std::mem::size_of::<Name>() == 16);

impl Name {
    /// The longest name stored in place.
    pub const INLINE: usize = 14;

    pub fn new(text: &str) -> Name {
        if text.len() <= Name::INLINE {
            let mut bytes = [0; Name::INLINE];
            bytes[..text.len()].copy_from_slice(text.as_bytes());
            Name(Repr::Inline {
                len: text.len() as u8,
                bytes,
            })
        } else {
            Name(Repr::Heap(Box::new(text.into())))
        }
    }

    pub fn as_str(&self) -> &str {
        match &self.0 {
            // SAFETY: `Name::new` copies a whole `&str` into `bytes[..len]` and nothing else
            // writes them, so they are valid UTF-8.
            Repr::Inline { len, bytes } => unsafe {
                std::str::from_utf8_unchecked(&bytes[..usize::from(*len)])
            },
            Repr::Heap(text) => text,
        }
    }
}

impl Default for Repr {
    fn default() -> Self {
        Repr::Inline {
            len: 0,
            bytes: [0; Name::INLINE],
        }
    }
}

impl Deref for Name {
    type Target = str;
    fn deref(&self) -> &str {
        self.as_str()
    }
}

impl AsRef<str> for Name {
    fn as_ref(&self) -> &str {
        self.as_str()
    }
}

impl Borrow<str> for Name {
    fn borrow(&self) -> &str {
        self.as_str()
    }
}

impl Hash for Name {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.as_str().hash(state);
    }
}

impl PartialOrd for Name {
    fn partial_cmp(&self, other: &Name) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Name {
    fn cmp(&self, other: &Name) -> std::cmp::Ordering {
        self.as_str().cmp(other.as_str())
    }
}

impl PartialEq<str> for Name {
    fn eq(&self, other: &str) -> bool {
        self.as_str() == other
    }
}

impl PartialEq<&str> for Name {
    fn eq(&self, other: &&str) -> bool {
        self.as_str() == *other
    }
}

impl PartialEq<Name> for str {
    fn eq(&self, other: &Name) -> bool {
        self == other.as_str()
    }
}

impl PartialEq<Name> for &str {
    fn eq(&self, other: &Name) -> bool {
        *self == other.as_str()
    }
}

impl From<&str> for Name {
    fn from(text: &str) -> Name {
        Name::new(text)
    }
}

impl From<&String> for Name {
    fn from(text: &String) -> Name {
        Name::new(text)
    }
}

impl From<String> for Name {
    fn from(text: String) -> Name {
        Name::new(&text)
    }
}

impl From<&Name> for String {
    fn from(name: &Name) -> String {
        name.as_str().to_owned()
    }
}

impl From<Name> for String {
    fn from(name: Name) -> String {
        name.as_str().to_owned()
    }
}

impl fmt::Display for Name {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self.as_str(), f)
    }
}

impl fmt::Debug for Name {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.as_str(), f)
    }
}

#[cfg(test)]
mod tests {
    use super::Name;
    use std::collections::hash_map::DefaultHasher;
    use std::hash::{Hash, Hasher};

    fn hash<T: Hash + ?Sized>(t: &T) -> u64 {
        let mut h = DefaultHasher::new();
        t.hash(&mut h);
        h.finish()
    }

    #[test]
    fn round_trips_short_long_and_non_ascii_text() {
        for text in [
            "",
            "a",
            "h12_345",
            "fourteen_bytes",
            "fifteen_bytes__",
            "ünïcødé_namé_long",
            "é",
        ] {
            let name = Name::new(text);
            assert_eq!(name.as_str(), text);
            assert_eq!(&*name, text);
            assert_eq!(name, text);
            assert_eq!(hash(&name), hash(text));
            assert_eq!(format!("{name}"), text);
            assert_eq!(format!("{name:?}"), format!("{text:?}"));
            assert_eq!(format!("{name:>20}"), format!("{text:>20}"));
        }
        assert_eq!(Name::new("fourteen_bytes").as_str().len(), Name::INLINE);
    }

    #[test]
    fn compares_and_orders_as_text_whether_inline_or_boxed() {
        let (short, long) = (Name::new("b"), Name::new("a_name_longer_than_fourteen"));
        assert!(long < short);
        assert_eq!(long.clone(), Name::new("a_name_longer_than_fourteen"));
        assert_ne!(short, long);
        assert_eq!(Name::default(), Name::new(""));
    }
}
