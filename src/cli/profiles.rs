//! `wireart profiles`: list the bundled machine profiles, or print one as TOML.

use super::exit::Classified;
use super::Ctx;
use wireart::machine::profile::{Profile, BUNDLED};

/// Arguments of `wireart profiles`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    action: Option<Action>,
}

#[derive(clap::Subcommand)]
enum Action {
    /// Print a profile as TOML (a bundled name or a .toml path), to copy and edit.
    Show {
        /// Bundled profile name or path to a .toml file.
        name: String,
    },
}

/// Run `wireart profiles`.
pub fn run(args: Args, _ctx: Ctx) -> anyhow::Result<()> {
    match args.action {
        None => {
            for (name, text) in BUNDLED {
                let p = Profile::from_toml(text, name).classified()?;
                println!("{name:<10} {}", p.machine.description);
            }
            Ok(())
        }
        Some(Action::Show { name }) => {
            if let Some(text) = Profile::bundled_text(&name) {
                print!("{text}");
            } else {
                let mut p = Profile::load(&name).classified()?;
                // Say the body explicitly, as the planner and simulator read it.
                p.body = Some(p.body());
                p.bending.head_depth_mm = 0.0;
                print!("{}", p.to_toml());
            }
            Ok(())
        }
    }
}
