//! `cargo xtask readme [--check]`: the README's validation section, generated from
//! `target/paper/table4.json` (written by `cargo xtask paper`), never typed by hand.
//!
//! Only the text between [`BEGIN`] and [`END`] in README.md is ever touched. `--check` changes
//! nothing and exits non-zero when that text differs from the generated section (for CI:
//! `cargo xtask paper && cargo xtask readme --check`).

use crate::table4::{markdown, Table4Json};
use crate::{paths, reject_unknown, Result};
use std::fs;

pub const BEGIN: &str = "<!-- validation:begin -->";
pub const END: &str = "<!-- validation:end -->";

pub fn run(args: &[String]) -> Result<()> {
    reject_unknown(args, &["--check"])?;
    let check = args.iter().any(|a| a == "--check");
    let json_path = paths::paper_dir().join("table4.json");
    let section = markdown::section(&Table4Json::read(&json_path)?);
    let readme_path = paths::workspace_root().join("README.md");
    let shown = paths::display(&readme_path);

    let readme = match fs::read_to_string(&readme_path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound && !check => {
            // No README yet: a title and the markers; the rest is written by hand later.
            format!("# StewartBumper\n\n{BEGIN}\n{END}\n")
        }
        Err(e) => return Err(format!("cannot read {shown}: {e}").into()),
    };
    let (start, end) = markers(&readme).ok_or_else(|| {
        format!("{shown} has no `{BEGIN}` … `{END}` pair (each once, in that order)")
    })?;
    let wanted = format!("\n\n{section}\n");
    if check {
        if readme[start..end] == wanted {
            println!("{shown}: the validation section matches table4.json");
            return Ok(());
        }
        let current = &readme[start..end];
        let first_difference = current
            .lines()
            .zip(wanted.lines())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| current.lines().count().min(wanted.lines().count()));
        return Err(format!(
            "{shown}: the validation section differs from what table4.json generates (first \
             difference in line {} of the section); run `cargo xtask readme`",
            first_difference + 1
        )
        .into());
    }
    let updated = format!("{}{wanted}{}", &readme[..start], &readme[end..]);
    if updated == readme {
        println!("{shown}: validation section already up to date");
    } else {
        fs::write(&readme_path, updated)?;
        println!("{shown}: validation section updated from table4.json");
    }
    Ok(())
}

/// Byte range strictly between the markers, if each occurs once and in order.
fn markers(text: &str) -> Option<(usize, usize)> {
    if text.matches(BEGIN).count() != 1 || text.matches(END).count() != 1 {
        return None;
    }
    let start = text.find(BEGIN)? + BEGIN.len();
    let end = text.find(END)?;
    (start <= end).then_some((start, end))
}
