//! Small helpers the examples share to read their command lines: `--key value` pairs with
//! clear errors, and no dependencies.

use crate::engine::EngineKind;

/// Parsed `--key value` arguments.
#[derive(Clone, Debug, Default)]
pub struct Args {
    pairs: Vec<(String, String)>,
    flags: Vec<String>,
}

impl Args {
    /// Parses the process arguments; `flags` are the keys that take no value. Exits with
    /// code 2 and a message on anything unknown.
    pub fn from_env(keys: &[&str], flags: &[&str], usage: &str) -> Args {
        match Args::parse(std::env::args().skip(1), keys, flags) {
            Ok(a) => a,
            Err(msg) => {
                eprintln!("error: {msg}\nusage: {usage}");
                std::process::exit(2);
            }
        }
    }

    /// Parses `args`.
    pub fn parse(args: impl IntoIterator<Item = String>, keys: &[&str], flags: &[&str]) -> Result<Args, String> {
        let mut out = Args::default();
        let mut it = args.into_iter();
        while let Some(a) = it.next() {
            let key = a.strip_prefix("--").ok_or_else(|| format!("unexpected argument '{a}'"))?;
            if flags.contains(&key) {
                out.flags.push(key.to_string());
            } else if keys.contains(&key) {
                let v = it.next().ok_or_else(|| format!("--{key} needs a value"))?;
                out.pairs.push((key.to_string(), v));
            } else {
                let mut known: Vec<String> = keys.iter().chain(flags).map(|k| format!("--{k}")).collect();
                known.sort();
                return Err(format!("unknown option '--{key}' (known: {})", known.join(", ")));
            }
        }
        Ok(out)
    }

    /// The value of `--key`, if given.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.pairs.iter().rev().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    /// True if the flag `--key` was given.
    pub fn flag(&self, key: &str) -> bool {
        self.flags.iter().any(|f| f == key)
    }

    /// The engine of `--engine` (default `default`), exiting with code 2 on a bad name.
    pub fn engine(&self, default: EngineKind) -> EngineKind {
        match self.get("engine") {
            None => default,
            Some(s) => EngineKind::parse(s).unwrap_or_else(|e| fail(&e.to_string())),
        }
    }

    /// `--preset`, one of `allowed` (default the first).
    pub fn preset<'a>(&'a self, allowed: &[&'a str]) -> &'a str {
        match self.get("preset") {
            None => allowed[0],
            Some(p) if allowed.contains(&p) => p,
            Some(p) => fail(&format!("--preset {p}: allowed {}", allowed.join(", "))),
        }
    }
}

/// Prints `msg` and exits with code 2 (bad input) .
pub fn fail(msg: &str) -> ! {
    eprintln!("error: {msg}");
    std::process::exit(2)
}
