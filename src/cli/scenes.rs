//! `bridge scenes` and `bridge scenes show NAME`.

use clap::{Args, Subcommand};

use crate::scene::builtin;

#[derive(Args, Debug)]
pub struct ScenesArgs {
    #[command(subcommand)]
    pub action: Option<ScenesAction>,
}

#[derive(Subcommand, Debug)]
pub enum ScenesAction {
    /// Print a built-in scene as JSON (a starting point for your own).
    Show { name: String },
}

pub fn main(a: ScenesArgs) -> i32 {
    match a.action {
        None => {
            let width = builtin::list()
                .iter()
                .map(|b| b.name.len())
                .max()
                .unwrap_or(0);
            for b in builtin::list() {
                println!("{:<width$} {}", b.name, b.summary);
            }
            0
        }
        Some(ScenesAction::Show { name }) => match builtin::get(&name) {
            Some(json) => {
                print!("{json}");
                0
            }
            None => {
                let names: Vec<&str> = builtin::list().iter().map(|b| b.name.as_str()).collect();
                eprintln!(
                    "error: no built-in scene '{name}' (built-ins: {})",
                    names.join(", ")
                );
                1
            }
        },
    }
}
