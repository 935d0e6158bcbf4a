//! `snow-dem study`: the speed-against-accuracy studies (docs/accuracy.md).

use std::path::PathBuf;

use clap::Args;
use snow_dem::lab::study::{self, StudySize, STUDIES};

type Error = Box<dyn std::error::Error>;

#[derive(Args, Debug)]
pub struct StudyArgs {
    /// The study to run (`--list` names them).
    #[arg(required_unless_present = "list")]
    name: Option<String>,
    /// Name the studies and stop.
    #[arg(long)]
    list: bool,
    /// Two settings per method and no repeated timing (seconds instead of minutes).
    #[arg(long)]
    reduced: bool,
    /// Output folder for study.csv, study.svg and study.png (default results/study/NAME).
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn study(args: StudyArgs) -> Result<(), Error> {
    if args.list {
        for s in STUDIES {
            println!("{:<16} {}", s.name, s.summary);
        }
        return Ok(());
    }
    let name = args.name.unwrap_or_default();
    let chosen = study::find(&name)?;
    let size = if args.reduced {
        StudySize::Reduced
    } else {
        StudySize::Full
    };
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from("results/study").join(chosen.name));
    let table = (chosen.run)(size)?;
    println!("{}: setting = {}; error of {}", table.name, table.setting, table.error);
    for p in &table.points {
        let error = if p.diverged {
            "diverged".to_string()
        } else {
            format!("{:.3e}", p.error)
        };
        println!(
            "  {:<30} setting {:<8} error {error:<10} {:.3e} s",
            p.method, p.setting, p.wall_s
        );
    }
    study::write(&table, &out)?;
    println!("wrote {}", out.display());
    Ok(())
}
