//! The drive filters in a scenario: each strategy's list lies under its descriptor's key in
//! `tuning.filters` ([`filters_path`](super::schema::filters_path)), and this is how
//! [`FiltersConfig`] reads and writes itself there: a struct whose fields are the strategies'
//! keys (`(cascaded_pfc: [...])`), each written only when it holds a filter, and the notch
//! placement's phase budget ([`PHASE_BUDGET_KEY`], written only when it is not the default).
//! Reading refuses an
//! unknown key, naming it and the keys allowed, as `deny_unknown_fields` does, and takes the
//! former names of [`FORMER_PATHS`] under `tuning.filters` (`cascaded`, `composite`) as the keys
//! they name now. The filters themselves, and the law that runs them, are `engine::control`'s;
//! their rows and checks are the [schema](super::schema)'s.

use std::fmt;

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::ser::{SerializeStruct as _, Serializer};
use serde::{Deserialize, Serialize};

use super::overrides::FORMER_PATHS;
use super::schema::join;
use crate::engine::control::strategy::{
    DEFAULT_PHASE_BUDGET_DEG, FILTERS_SECTION, FiltersConfig, Strategy,
};

/// The name of the filters' struct, as a RON file may write it and its errors name it.
const STRUCT_NAME: &str = "FiltersConfig";

/// The key of the notch placement's phase budget in the filters' struct
/// ([`FiltersConfig::phase_budget_deg`]).
pub const PHASE_BUDGET_KEY: &str = "phase_budget_deg";

/// The fields of the filters' struct: every strategy's key, in [`Strategy::ALL`]'s order, then
/// [`PHASE_BUDGET_KEY`].
const KEYS: [&str; Strategy::ALL.len() + 1] = {
    let mut keys = [PHASE_BUDGET_KEY; Strategy::ALL.len() + 1];
    let mut i = 0;
    while i < Strategy::ALL.len() {
        keys[i] = Strategy::ALL[i].key();
        i += 1;
    }
    keys
};

/// Whether `budget_deg` is the default phase budget (not written).
fn is_default_budget(budget_deg: f64) -> bool {
    budget_deg == DEFAULT_PHASE_BUDGET_DEG
}

/// The strategy whose filters `key` names: the strategy of that key, or the one a former name
/// under `tuning.filters` stands for now.
fn strategy_of(key: &str) -> Option<Strategy> {
    Strategy::from_key(key).or_else(|| {
        let former = join(FILTERS_SECTION, key);
        FORMER_PATHS
            .iter()
            .find(|(path, _)| *path == former)
            .and_then(|(_, now)| now.strip_prefix(FILTERS_SECTION)?.strip_prefix('.'))
            .and_then(Strategy::from_key)
    })
}

impl Serialize for FiltersConfig {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let budget = !is_default_budget(self.phase_budget_deg);
        let written = Strategy::ALL
            .iter()
            .filter(|&&s| !self.of(s).is_empty())
            .count()
            + usize::from(budget);
        let mut out = serializer.serialize_struct(STRUCT_NAME, written)?;
        for &strategy in Strategy::ALL {
            let filters = self.of(strategy);
            if filters.is_empty() {
                out.skip_field(strategy.key())?;
            } else {
                out.serialize_field(strategy.key(), filters)?;
            }
        }
        if budget {
            out.serialize_field(PHASE_BUDGET_KEY, &self.phase_budget_deg)?;
        } else {
            out.skip_field(PHASE_BUDGET_KEY)?;
        }
        out.end()
    }
}

impl<'de> Deserialize<'de> for FiltersConfig {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_struct(STRUCT_NAME, &KEYS, FiltersVisitor)
    }
}

/// Reads the filters' struct, key by key; a missing key is a strategy without filters.
struct FiltersVisitor;

impl<'de> Visitor<'de> for FiltersVisitor {
    type Value = FiltersConfig;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "struct {STRUCT_NAME}")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<FiltersConfig, A::Error> {
        let mut filters = FiltersConfig::default();
        let mut read = Vec::new();
        let mut budget_read = false;
        while let Some(key) = map.next_key()? {
            match key {
                FiltersKey::Budget => {
                    if budget_read {
                        return Err(de::Error::duplicate_field(PHASE_BUDGET_KEY));
                    }
                    budget_read = true;
                    filters.phase_budget_deg = map.next_value()?;
                }
                FiltersKey::Strategy(strategy) => {
                    if read.contains(&strategy) {
                        return Err(de::Error::duplicate_field(strategy.key()));
                    }
                    read.push(strategy);
                    *filters.of_mut(strategy) = map.next_value()?;
                }
            }
        }
        Ok(filters)
    }
}

/// A key of the filters' struct: the strategy it names, or the phase budget.
enum FiltersKey {
    /// A strategy's list.
    Strategy(Strategy),
    /// [`PHASE_BUDGET_KEY`].
    Budget,
}

impl<'de> Deserialize<'de> for FiltersKey {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_identifier(FiltersKeyVisitor)
    }
}

/// Reads a key of the filters' struct.
struct FiltersKeyVisitor;

impl Visitor<'_> for FiltersKeyVisitor {
    type Value = FiltersKey;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "a strategy's key or the phase budget: {}",
            KEYS.join(", ")
        )
    }

    fn visit_str<E: de::Error>(self, key: &str) -> Result<FiltersKey, E> {
        if key == PHASE_BUDGET_KEY {
            return Ok(FiltersKey::Budget);
        }
        strategy_of(key)
            .map(FiltersKey::Strategy)
            .ok_or_else(|| E::unknown_field(key, &KEYS))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::control::filter::{DriveFilter, FilterConfig, FilterPlace};

    fn low_pass() -> Vec<DriveFilter> {
        vec![DriveFilter {
            place: FilterPlace::CurrentSetpoint,
            filter: FilterConfig::LowPass {
                frequency_hz: 300.0,
                damping_ratio: 0.7,
            },
        }]
    }

    #[test]
    fn each_strategys_filters_are_written_under_its_key_and_read_back() {
        for &strategy in Strategy::ALL {
            let mut filters = FiltersConfig::default();
            *filters.of_mut(strategy) = low_pass();
            let text = ron::to_string(&filters).expect("plain data");
            assert!(
                text.starts_with(&format!("({}:[", strategy.key())),
                "{text} is the list under {}'s key alone",
                strategy.key()
            );
            let back: FiltersConfig = ron::from_str(&text).expect("reads back");
            assert_eq!(back, filters, "{text} reads back");
        }
        assert_eq!(
            ron::to_string(&FiltersConfig::default()).expect("plain data"),
            "()",
            "no key without a filter"
        );
    }

    #[test]
    fn a_former_name_reads_as_the_key_it_names_now() {
        let mut now = FiltersConfig::default();
        *now.of_mut(Strategy::CascadedPfc) = low_pass();
        let list = ron::to_string(&low_pass()).expect("plain data");
        let former: FiltersConfig =
            ron::from_str(&format!("(cascaded: {list})")).expect("the former name reads");
        assert_eq!(former, now, "cascaded is cascaded_pfc");
        let both = ron::from_str::<FiltersConfig>(&format!("(cascaded: {list}, cascaded_pfc: [])"));
        assert!(both.is_err(), "one list under two names is refused");
    }

    #[test]
    fn the_phase_budget_is_written_only_when_it_is_not_the_default_and_reads_back() {
        let mut filters = FiltersConfig::default();
        filters.phase_budget_deg = 40.0;
        let text = ron::to_string(&filters).expect("plain data");
        assert_eq!(text, "(phase_budget_deg:40.0)", "the budget alone");
        let back: FiltersConfig = ron::from_str(&text).expect("reads back");
        assert_eq!(back, filters, "{text} reads back");
        let default: FiltersConfig = ron::from_str("()").expect("reads");
        assert_eq!(
            default.phase_budget_deg, DEFAULT_PHASE_BUDGET_DEG,
            "a file without it has the default"
        );
        let twice = ron::from_str::<FiltersConfig>("(phase_budget_deg: 10, phase_budget_deg: 20)");
        assert!(twice.is_err(), "one budget");
    }

    #[test]
    fn an_unknown_key_is_refused_naming_it_and_the_keys() {
        let err = ron::from_str::<FiltersConfig>("(cascade: [])")
            .expect_err("no such key")
            .to_string();
        assert!(
            err.contains("`cascade`")
                && err.contains(STRUCT_NAME)
                && KEYS.iter().all(|k| err.contains(&format!("`{k}`"))),
            "{err}"
        );
    }
}
