//! Scripted input (`--at FRAME:ACTION`, repeatable): what the viewer does after a given number
//! of presented frames, so tests and demos drive the window as a user would: press a key,
//! resize, minimise and restore.

use crate::error::{Error, Result};

#[derive(Clone, Debug, PartialEq)]
pub enum ScriptAction {
    /// A key press, named as in the controls table (`2`, `g`, `space`, `f12`, ...).
    Key(String),
    /// Ask the window system for this inner size.
    Resize(u32, u32),
    Minimize,
    Restore,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ScriptStep {
    /// Runs before the frame that follows this many presented frames.
    pub after_frames: u64,
    pub action: ScriptAction,
}

/// Parses `FRAME:ACTION` with ACTION one of `key=NAME`, `resize=WxH`, `minimize`, `restore`.
pub fn parse_step(text: &str) -> Result<ScriptStep> {
    let bad = |why: &str| {
        Error::invalid(
            "--at",
            format!("{text:?}: {why} (expected FRAME:key=NAME|resize=WxH|minimize|restore)"),
        )
    };
    let (frame, action) = text.split_once(':').ok_or_else(|| bad("no ':'"))?;
    let after_frames = frame.trim().parse::<u64>().map_err(|_| bad("FRAME is not a frame count"))?;
    let action = match action.trim() {
        "minimize" => ScriptAction::Minimize,
        "restore" => ScriptAction::Restore,
        other => match other.split_once('=') {
            Some(("key", name)) if !name.is_empty() => ScriptAction::Key(name.to_string()),
            Some(("resize", size)) => {
                let side = |s: &str| s.trim().parse::<u32>().ok().filter(|v| (1..=16_384).contains(v));
                let (w, h) = size
                    .split_once(['x', 'X'])
                    .and_then(|(w, h)| side(w).zip(side(h)))
                    .ok_or_else(|| bad("WxH needs sides of 1..=16384"))?;
                ScriptAction::Resize(w, h)
            }
            _ => return Err(bad("unknown action")),
        },
    };
    Ok(ScriptStep { after_frames, action })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_parse_and_bad_ones_are_errors() {
        assert_eq!(
            parse_step("3:key=2").unwrap(),
            ScriptStep { after_frames: 3, action: ScriptAction::Key("2".into()) }
        );
        assert_eq!(parse_step("10:resize=320x200").unwrap().action, ScriptAction::Resize(320, 200));
        assert_eq!(parse_step("0:minimize").unwrap().action, ScriptAction::Minimize);
        assert_eq!(parse_step("7:restore").unwrap().action, ScriptAction::Restore);
        for bad in ["key=2", "x:key=2", "3:key=", "3:resize=0x10", "3:resize=99999x10", "3:jump"] {
            assert!(parse_step(bad).is_err(), "{bad}");
        }
    }
}
