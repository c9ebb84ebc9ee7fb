//! Prints a whole-env script as the Gymnasium env file the page's "Baixar como Python" gives
//! ([`reforco::rl::script::export::to_gymnasium`]).
//!
//! ```text
//! cargo run --release --example export_script -- lessons/scripts/robo_alcanca_objetivo.py [ENV_ID]
//! ```
//!
//! `ENV_ID` defaults to `meu/<FileName>-v0` (`robo_alcanca_objetivo.py` →
//! `meu/RoboAlcancaObjetivo-v0`); the class is named after it. The script is compiled first, as
//! the server does, so an invalid one is refused, and its `max_episode_steps` is the one
//! registered.

use reforco::rl::script::export::{class_name_for, export};
use reforco::rl::script::{ScriptKind, ScriptSource};

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("uso: export_script SCRIPT.py [ENV_ID]");
        std::process::exit(2);
    };
    let source = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        eprintln!("{path}: {e}");
        std::process::exit(1);
    });
    let env_id = args.next().unwrap_or_else(|| {
        let stem = std::path::Path::new(&path)
            .file_stem()
            .map_or("Ambiente".into(), |s| s.to_string_lossy().into_owned());
        format!("meu/{}-v0", class_name_for(&stem))
    });
    let script = ScriptSource {
        env_id: env_id.clone(),
        kind: ScriptKind::Env,
        source,
    };
    match export(&script) {
        Ok((file, _)) => print!("{file}"),
        Err(e) => {
            eprintln!("{path}: {e}");
            std::process::exit(1);
        }
    }
}
