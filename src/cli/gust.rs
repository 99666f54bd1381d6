//! `uvlm-fmu gust`: peak root loads of a case against the 1-cosine gust gradient length, one
//! coupled run per length in parallel (docs/gusts.md).

use anyhow::{bail, Context};
use std::path::{Path, PathBuf};
use uvlm_fmu::analysis::case::AeroelasticCase;
use uvlm_fmu::analysis::gust_loads::{gust_sweep, DesignVelocity, GustPeaks, GustResponse};
use uvlm_fmu::analysis::linear_gust::linear_gust_response_of_case;
use uvlm_fmu::output::csv::CsvWriter;
use uvlm_fmu::output::plot::{plot_stacked, plot_time_histories, Series};

/// Options of the subcommand.
#[derive(clap::Args)]
pub struct Args {
    /// Case file (JSON; see examples/cases/).
    #[arg(long)]
    case: PathBuf,
    /// Gust gradient lengths H as FROM:TO:COUNT (m): COUNT lengths evenly spaced from FROM to
    /// TO, both included (CS-25.341 asks for 9 m to 107 m).
    #[arg(long, default_value = "9:107:12")]
    lengths: String,
    /// Design gust velocity U_ds (m/s, up), the same for every length.
    #[arg(
        long,
        conflicts_with = "reference_velocity",
        required_unless_present = "reference_velocity"
    )]
    velocity: Option<f64>,
    /// Reference gust velocity U_ref (m/s): U_ds = U_ref (H / 107 m)^(1/6).
    #[arg(long)]
    reference_velocity: Option<f64>,
    /// Flight speed (m/s); default the case's history_speed_m_s, else its aero.freestream_m_s.
    #[arg(long)]
    speed: Option<f64>,
    #[command(flatten)]
    lattice: super::LatticeOverrides,
    /// Also fly every gust through the case's linearized lattice (its state space with the
    /// structure by the trapezoidal rule) and print its peak root bending beside the
    /// time-marching one.
    #[arg(long)]
    linear: bool,
    /// Output directory.
    #[arg(long, default_value = "gust_out")]
    out: PathBuf,
}

/// Parse `FROM:TO:COUNT` into the lengths (m).
fn parse_lengths(text: &str) -> anyhow::Result<Vec<f64>> {
    let parts: Vec<&str> = text.split(':').collect();
    let [from, to, count] = parts.as_slice() else {
        bail!("--lengths {text:?} must be FROM:TO:COUNT, e.g. 9:107:12");
    };
    let number = |s: &str| -> anyhow::Result<f64> {
        s.trim()
            .parse::<f64>()
            .with_context(|| format!("--lengths {text:?}: {s:?} is not a number"))
    };
    let (from, to) = (number(from)?, number(to)?);
    let count: usize = count
        .trim()
        .parse()
        .with_context(|| format!("--lengths {text:?}: count {count:?} is not a whole number"))?;
    if !(from.is_finite() && to.is_finite() && from > 0.0 && to >= from) {
        bail!("--lengths {text:?}: the lengths must be positive and finite with FROM <= TO");
    }
    match count {
        0 => bail!("--lengths {text:?}: count 0 runs nothing"),
        1 if to != from => bail!("--lengths {text:?}: one length needs FROM = TO"),
        1 => Ok(vec![from]),
        n => Ok((0..n)
            .map(|i| from + (to - from) * i as f64 / (n - 1) as f64)
            .collect()),
    }
}

/// The design velocity from the two exclusive options.
fn design_velocity(args: &Args) -> anyhow::Result<DesignVelocity> {
    let (name, value, design) = match (args.velocity, args.reference_velocity) {
        (Some(v), _) => ("--velocity", v, DesignVelocity::Fixed(v)),
        (None, Some(v)) => ("--reference-velocity", v, DesignVelocity::Reference(v)),
        (None, None) => bail!("give --velocity or --reference-velocity"),
    };
    if !value.is_finite() {
        bail!("{name} {value} m/s must be finite");
    }
    Ok(design)
}

/// Run the sweep; print the table; write gust_peaks.csv, gust_peaks.png and the critical gust's
/// history (critical_gust.csv, critical_gust.png).
pub fn run(args: &Args) -> anyhow::Result<()> {
    let lengths = parse_lengths(&args.lengths)?;
    let design = design_velocity(args)?;
    let mut case = AeroelasticCase::load(&args.case)?;
    args.lattice.apply(&mut case)?;
    case.validate()?;
    let speed = args
        .speed
        .or(case.history_speed_m_s)
        .unwrap_or(case.aero.freestream_m_s);
    if !(speed.is_finite() && speed > 0.0) {
        bail!("--speed {speed} m/s must be positive and finite");
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    eprintln!(
        "{}: {} gusts at {speed} m/s, H from {} to {} m",
        case.name,
        lengths.len(),
        lengths[0],
        lengths[lengths.len() - 1]
    );
    let responses = gust_sweep(&case, speed, &lengths, design)?;
    let peaks: Vec<GustPeaks> = responses.iter().map(GustResponse::peaks).collect();
    print_table(&peaks);
    write_peaks(&args.out, &peaks)?;
    let critical = responses
        .iter()
        .zip(&peaks)
        .max_by(|a, b| {
            a.1.largest_bending_n_m()
                .total_cmp(&b.1.largest_bending_n_m())
        })
        .map(|(r, _)| r)
        .context("no gust run")?;
    write_history(&args.out, critical)?;
    if args.linear {
        print_linear_peaks(&case, speed, &peaks)?;
    }
    eprintln!(
        "critical gust H = {} m; wrote {}",
        critical.gradient_length_m,
        args.out.display()
    );
    Ok(())
}

/// The peak root bending of each gust from the linearized lattice, beside the time-marching one.
fn print_linear_peaks(
    case: &AeroelasticCase,
    speed: f64,
    peaks: &[GustPeaks],
) -> anyhow::Result<()> {
    println!("\n| H (m) | linear bending max (N m) | linear bending min (N m) | vs time marching (max) |");
    println!("|---:|---:|---:|---:|");
    for p in peaks {
        let linear =
            linear_gust_response_of_case(case, speed, p.gradient_length_m, p.design_velocity_m_s)?;
        let bending = &linear.root_bending_n_m;
        let (max, min) = bending
            .iter()
            .fold((f64::NEG_INFINITY, f64::INFINITY), |(hi, lo), v| {
                (hi.max(*v), lo.min(*v))
            });
        println!(
            "| {:.2} | {max:.5e} | {min:.5e} | {:+.2} % |",
            p.gradient_length_m,
            100.0 * (max / p.bending_n_m.0 - 1.0)
        );
    }
    Ok(())
}

fn print_table(peaks: &[GustPeaks]) {
    println!(
        "| H (m) | U_ds (m/s) | bending max (N m) | bending min (N m) | shear max (N) | shear min (N) | tip max (m) | tip min (m) |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|");
    for p in peaks {
        println!(
            "| {:.2} | {:.3} | {:.5e} | {:.5e} | {:.5e} | {:.5e} | {:.4e} | {:.4e} |",
            p.gradient_length_m,
            p.design_velocity_m_s,
            p.bending_n_m.0,
            p.bending_n_m.1,
            p.shear_n.0,
            p.shear_n.1,
            p.tip_deflection_m.0,
            p.tip_deflection_m.1
        );
    }
}

fn write_peaks(out: &Path, peaks: &[GustPeaks]) -> anyhow::Result<()> {
    let header = [
        "H_m",
        "U_ds_m_s",
        "bending_max_N_m",
        "bending_min_N_m",
        "shear_max_N",
        "shear_min_N",
        "tip_max_m",
        "tip_min_m",
    ];
    let mut csv = CsvWriter::create(&out.join("gust_peaks.csv"), &header)?;
    let column = |f: fn(&GustPeaks) -> f64| peaks.iter().map(f).collect::<Vec<f64>>();
    let columns = [
        column(|p| p.gradient_length_m),
        column(|p| p.design_velocity_m_s),
        column(|p| p.bending_n_m.0),
        column(|p| p.bending_n_m.1),
        column(|p| p.shear_n.0),
        column(|p| p.shear_n.1),
        column(|p| p.tip_deflection_m.0),
        column(|p| p.tip_deflection_m.1),
    ];
    for i in 0..peaks.len() {
        let row: Vec<f64> = columns.iter().map(|c| c[i]).collect();
        csv.row(&row)?;
    }
    if peaks.len() >= 2 {
        let series: Vec<Series<'_>> = header[2..]
            .iter()
            .zip(&columns[2..])
            .map(|(label, values)| Series { label, values })
            .collect();
        plot_stacked(
            &out.join("gust_peaks.png"),
            "peak root loads and tip deflection against the gust gradient length",
            "gradient length H (m)",
            &columns[0],
            &series,
        )
        .map_err(anyhow::Error::msg)?;
    }
    Ok(())
}

fn write_history(out: &Path, r: &GustResponse) -> anyhow::Result<()> {
    let header = [
        "time_s",
        "w_gust_m_s",
        "root_shear_N",
        "root_bending_N_m",
        "tip_deflection_m",
    ];
    let mut csv = CsvWriter::create(&out.join("critical_gust.csv"), &header)?;
    for i in 0..r.time_s.len() {
        csv.row(&[
            r.time_s[i],
            r.w_gust_m_s[i],
            r.root_shear_n[i],
            r.root_bending_n_m[i],
            r.tip_deflection_m[i],
        ])?;
    }
    let series = [
        Series {
            label: "w_gust (m/s)",
            values: &r.w_gust_m_s,
        },
        Series {
            label: "root shear (N)",
            values: &r.root_shear_n,
        },
        Series {
            label: "root bending (N m)",
            values: &r.root_bending_n_m,
        },
        Series {
            label: "tip deflection (m)",
            values: &r.tip_deflection_m,
        },
    ];
    plot_time_histories(
        &out.join("critical_gust.png"),
        &format!(
            "critical 1-cosine gust: H = {} m, U_ds = {:.3} m/s",
            r.gradient_length_m, r.design_velocity_m_s
        ),
        &r.time_s,
        &series,
    )
    .map_err(anyhow::Error::msg)
}

#[cfg(test)]
mod tests {
    use super::parse_lengths;

    #[test]
    fn lengths_parse_and_bad_ones_are_named() {
        assert_eq!(parse_lengths("9:107:3").unwrap(), vec![9.0, 58.0, 107.0]);
        assert_eq!(parse_lengths("20:20:1").unwrap(), vec![20.0]);
        for bad in [
            "0:10:3", "-5:10:3", "10:5:3", "9:107", "9:107:0", "a:107:3", "9:inf:2",
        ] {
            let e = parse_lengths(bad).unwrap_err().to_string();
            assert!(e.contains(bad), "{bad}: {e}");
        }
    }
}
