//! `shoal lineage`: the family tree and trait means per generation of a run with life, read
//! from its summary (`shoal run --summary-json`), a snapshot or its recording (`shoal run
//! --out`); `--json`, and `--svg` plots (population and generations over time, trait means
//! per generation).

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context};
use plotters::prelude::*;
use shoal::record::lineage::{generations, tree, GenerationStats, LifeReport, LifeReportBuilder};
use shoal::record::run::Snapshot;
use shoal::record::{RecordingReader, RunSummary, MAGIC};

use crate::run::Invalid;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// A run summary (`shoal run --summary-json FILE`), a snapshot or a recording (`shoal run
    /// --out FILE`) of a scene with `[life]`.
    file: PathBuf,
    /// Print JSON: the counts, the census and each generation's figures.
    #[arg(long)]
    json: bool,
    /// Only the fishes of this species (by name) in the generations' figures.
    #[arg(long)]
    species: Option<String>,
    /// Lines of the family tree to print (0: none).
    #[arg(long, default_value_t = 60)]
    tree_lines: usize,
    /// Write an SVG: population and generation over time, and trait means per generation.
    #[arg(long)]
    svg: Option<PathBuf>,
}

/// The life a recording's frames carry, read as they stream (a cut file gives what its whole
/// frames hold).
fn read_recording(path: &Path) -> anyhow::Result<LifeReport> {
    let invalid = |why: String| anyhow::Error::new(Invalid(format!("{}: {why}", path.display())));
    let file = std::fs::File::open(path).with_context(|| format!("reading {}", path.display()))?;
    let mut rec = RecordingReader::new(std::io::BufReader::new(file)).map_err(|e| invalid(e.to_string()))?;
    let species = rec.header().species.iter().map(|s| s.name.clone()).collect();
    let mut b = LifeReportBuilder::new(species);
    while let Some(f) = rec.next_frame().map_err(|e| invalid(e.to_string()))? {
        b.add(&f);
    }
    b.finish().ok_or_else(|| {
        invalid(
            "the recording carries no life (its scene has no [life] table, or it was written in format version 1, before recordings kept it)"
                .into(),
        )
    })
}

fn read(path: &Path) -> anyhow::Result<LifeReport> {
    let mut magic = [0u8; 8];
    let is_recording = std::fs::File::open(path)
        .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut magic))
        .is_ok_and(|()| magic == MAGIC);
    if is_recording {
        return read_recording(path);
    }
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let invalid = |why: String| anyhow::Error::new(Invalid(format!("{}: {why}", path.display())));
    if text.contains("\"shoal-snapshot\"") {
        let snap = Snapshot::from_json(&text).map_err(invalid)?;
        let (_, world) = snap.world().map_err(invalid)?;
        return LifeReport::of(&world)
            .ok_or_else(|| invalid("the snapshot's scene has no [life] table".into()));
    }
    let s: RunSummary =
        serde_json::from_str(&text).map_err(|e| invalid(format!("not a run summary: {e}")))?;
    s.life.ok_or_else(|| invalid("the run had no life (its scene has no [life] table)".into()))
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let r = read(&a.file)?;
    let gens = generations(&r, a.species.as_deref());
    if let Some(p) = &a.svg {
        plot(&r, &gens, p)?;
    }
    if a.json {
        let v =
            serde_json::json!({ "counts": r.counts, "end": r.end, "census": r.census, "generations": gens });
        outln!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    let c = r.counts;
    outln!(
        "{} fishes over {:.0} s: {} spawnings, eggs {} laid / {} fertilized / {} eaten / {} hatched, {} grown; deaths: {} eaten, {} starved",
        r.ledger.len(),
        r.end,
        c.spawnings,
        c.eggs_laid,
        c.eggs_fertilized,
        c.eggs_eaten,
        c.hatched,
        c.grown,
        c.eaten,
        c.starved
    );
    let shown = ["length_scale", "f0", "f1", "r", "persistence", "p0", "p1", "box_forward", "schools"];
    out!("{:>4} {:>5} {:>5} {:>5} {:>5} {:>5}", "gen", "fish", "eaten", "starv", "alive", "kids");
    for t in shown {
        out!(" {t:>12}");
    }
    outln!();
    for g in &gens {
        out!(
            "{:>4} {:>5} {:>5} {:>5} {:>5} {:>5.2}",
            g.generation,
            g.count,
            g.eaten,
            g.starved,
            g.alive,
            g.children
        );
        for t in shown {
            out!(" {:>12.5}", g.means[t]);
        }
        outln!();
    }
    if a.tree_lines > 0 {
        outln!("\nfamily tree (children under their mother):");
        out!("{}", tree(&r, a.tree_lines));
    }
    Ok(())
}

fn plot(r: &LifeReport, gens: &[GenerationStats], path: &Path) -> anyhow::Result<()> {
    let e = |e: &dyn std::fmt::Display| anyhow!("{}: {e}", path.display());
    let root = SVGBackend::new(path, (900, 720)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let (top, bottom) = root.split_vertically(360);
    let tmax = r.census.last().map_or(1.0, |c| c.time).max(1.0);
    let nmax = r.census.iter().map(|c| c.alive.max(c.max_generation)).max().unwrap_or(1) as f64 * 1.1 + 1.0;
    let mut chart = ChartBuilder::on(&top)
        .caption("population and generations", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(48)
        .build_cartesian_2d(0.0..tmax, 0.0..nmax)
        .map_err(|x| e(&x))?;
    chart.configure_mesh().x_desc("time (s)").y_desc("fishes / generation").draw().map_err(|x| e(&x))?;
    type Figure = fn(&shoal::world::life::Census) -> f64;
    let series: [(&str, RGBColor, Figure); 4] = [
        ("alive", BLUE, |c| f64::from(c.alive)),
        ("larvae", CYAN, |c| f64::from(c.larvae)),
        ("max generation", RED, |c| f64::from(c.max_generation)),
        ("mean generation", MAGENTA, |c| c.mean_generation),
    ];
    for (name, color, f) in series {
        chart
            .draw_series(LineSeries::new(r.census.iter().map(|c| (c.time, f(c))), color))
            .map_err(|x| e(&x))?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color));
    }
    chart.configure_series_labels().border_style(BLACK).background_style(WHITE).draw().map_err(|x| e(&x))?;

    // Trait means per generation, each relative to the founders' mean.
    let gmax = gens.last().map_or(1, |g| g.generation).max(1) as f64;
    let traits = ["length_scale", "f0", "f1", "r", "persistence", "p0", "p1", "box_forward"];
    let rel = |g: &GenerationStats, t: &str| {
        let base = gens.first().map_or(1.0, |g0| g0.means[t]);
        if base.abs() > 1e-12 {
            g.means[t] / base
        } else {
            1.0
        }
    };
    let (lo, hi) = gens
        .iter()
        .flat_map(|g| traits.iter().map(move |t| rel(g, t)))
        .fold((0.9f64, 1.1f64), |(a, b), v| (a.min(v), b.max(v)));
    let mut chart = ChartBuilder::on(&bottom)
        .caption("trait means per generation (relative to the founders')", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(48)
        .build_cartesian_2d(0.0..gmax, lo..hi)
        .map_err(|x| e(&x))?;
    chart.configure_mesh().x_desc("generation").y_desc("mean / founders' mean").draw().map_err(|x| e(&x))?;
    for (k, t) in traits.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        chart
            .draw_series(LineSeries::new(gens.iter().map(|g| (f64::from(g.generation), rel(g, t))), color))
            .map_err(|x| e(&x))?
            .label(*t)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color));
    }
    chart.configure_series_labels().border_style(BLACK).background_style(WHITE).draw().map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))?;
    Ok(())
}
