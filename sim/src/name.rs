//! Scenario names: they become the stem of the output files (`NAME.csv`, `NAME.png`,
//! `NAME.svg`), so they are validated once, when parsed, and cannot change afterwards.

use std::fmt;

/// A validated scenario name: 1 to [`ScenarioName::MAX_LEN`] characters from `A–Z a–z 0–9 _ -`,
/// starting with a letter or a digit, and not a name the outputs reserve
/// ([`ScenarioName::RESERVED`]). So it is one path component, never hidden, never an option, the
/// same stem for every output, and leaves room for an extension and a run-number suffix.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ScenarioName(String);

/// Why a text is not a scenario name.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum NameError {
    /// Empty.
    #[error("a name cannot be empty")]
    Empty,
    /// Longer than [`ScenarioName::MAX_LEN`] characters.
    #[error("a name has at most {max} characters (this one has {len})", max = ScenarioName::MAX_LEN)]
    TooLong {
        /// Its length in characters.
        len: usize,
    },
    /// A character outside the set, or a leading `_` / `-`.
    #[error(
        "a name uses only letters, digits, `_` and `-` and starts with a letter or a digit \
         (found {found:?} at position {position})"
    )]
    Character {
        /// The offending character.
        found: char,
        /// Its position (0-based, in characters).
        position: usize,
    },
    /// A name an output of quadsim or a common file system reserves.
    #[error("`{0}` is reserved (it names another output, or a device on Windows)")]
    Reserved(String),
}

impl ScenarioName {
    /// Longest name, in characters.
    pub const MAX_LEN: usize = 48;

    /// Names that would collide with another output (`fig6_saturation.png`, the tables, the
    /// results) or that Windows reserves; compared without regard to case.
    pub const RESERVED: &'static [&'static str] = &[
        "fig6_saturation",
        "results",
        "tables",
        "campaign",
        "campaign_summary",
        "con",
        "prn",
        "aux",
        "nul",
        "com1",
        "com2",
        "com3",
        "com4",
        "com5",
        "com6",
        "com7",
        "com8",
        "com9",
        "lpt1",
        "lpt2",
        "lpt3",
        "lpt4",
        "lpt5",
        "lpt6",
        "lpt7",
        "lpt8",
        "lpt9",
    ];

    /// Validates `text` as a name.
    pub fn new(text: &str) -> Result<ScenarioName, NameError> {
        let len = text.chars().count();
        if len == 0 {
            return Err(NameError::Empty);
        }
        if len > Self::MAX_LEN {
            return Err(NameError::TooLong { len });
        }
        for (position, c) in text.chars().enumerate() {
            let allowed = c.is_ascii_alphanumeric() || (position > 0 && (c == '_' || c == '-'));
            if !allowed {
                return Err(NameError::Character { found: c, position });
            }
        }
        if Self::RESERVED.iter().any(|r| r.eq_ignore_ascii_case(text)) {
            return Err(NameError::Reserved(text.to_string()));
        }
        Ok(ScenarioName(text.to_string()))
    }

    /// The name of run `index` of a campaign on this scenario, `NAME_runNNNNN` (at most 24 more
    /// characters, the same character set).
    pub fn numbered(&self, index: usize) -> ScenarioName {
        ScenarioName(format!("{}_run{index:05}", self.0))
    }

    /// The name.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// `NAME.extension`.
    pub fn file(&self, extension: &str) -> String {
        format!("{}.{extension}", self.0)
    }
}

impl fmt::Display for ScenarioName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl PartialEq<str> for ScenarioName {
    fn eq(&self, other: &str) -> bool {
        self.0 == other
    }
}

impl PartialEq<&str> for ScenarioName {
    fn eq(&self, other: &&str) -> bool {
        self.0 == *other
    }
}

impl serde::Serialize for ScenarioName {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn path_like_and_odd_names_are_rejected() {
        for (text, expected) in [
            ("", NameError::Empty),
            (
                "../x",
                NameError::Character {
                    found: '.',
                    position: 0,
                },
            ),
            (
                "/abs",
                NameError::Character {
                    found: '/',
                    position: 0,
                },
            ),
            (
                "hover.v2",
                NameError::Character {
                    found: '.',
                    position: 5,
                },
            ),
            (
                "-rf",
                NameError::Character {
                    found: '-',
                    position: 0,
                },
            ),
            (
                "a b",
                NameError::Character {
                    found: ' ',
                    position: 1,
                },
            ),
            (
                "é",
                NameError::Character {
                    found: 'é',
                    position: 0,
                },
            ),
            (
                "Fig6_Saturation",
                NameError::Reserved("Fig6_Saturation".into()),
            ),
            ("NUL", NameError::Reserved("NUL".into())),
        ] {
            assert_eq!(ScenarioName::new(text), Err(expected), "{text:?}");
        }
        let long = "a".repeat(ScenarioName::MAX_LEN + 1);
        assert_eq!(
            ScenarioName::new(&long),
            Err(NameError::TooLong { len: 49 })
        );
        assert!(ScenarioName::new(&long[1..]).is_ok());
    }

    #[test]
    fn valid_names_give_one_stem() {
        let n = ScenarioName::new("fb_perturbed-2").unwrap();
        assert_eq!(n.file("csv"), "fb_perturbed-2.csv");
        assert_eq!(n.numbered(7).as_str(), "fb_perturbed-2_run00007");
    }
}
