//! `uvlm-fmu static`: the static aeroelastic solution of an elastic wing (the paper's Fig. 5),
//! or its divergence, with the divergence speed from the lattice and from strip theory.

use anyhow::Context;
use std::path::PathBuf;
use uvlm_fmu::analysis::case::{AeroelasticCase, ResolvedStructure};
use uvlm_fmu::analysis::static_aeroelastic::{
    divergence_dynamic_pressure, static_solution, StaticOptions,
};
use uvlm_fmu::analysis::strip_theory::{modal_divergence_pressure, StripPlanform};

/// Options of the subcommand.
#[derive(clap::Args)]
pub struct Args {
    /// Case file of an elastic wing (JSON; see examples/cases/).
    #[arg(long)]
    case: PathBuf,
    /// Free-stream speed (m/s); default the lowest speed of the case's sweep.
    #[arg(long)]
    speed: Option<f64>,
    /// Static angle of attack (degrees), overriding the case.
    #[arg(long)]
    angle_deg: Option<f64>,
    /// Air density (kg/m^3), overriding the case.
    #[arg(long)]
    density: Option<f64>,
    #[command(flatten)]
    lattice: super::LatticeOverrides,
    /// Upper bound on load-shape iterations.
    #[arg(long, default_value_t = 200)]
    max_iterations: usize,
}

/// Run the subcommand.
pub fn run(args: &Args) -> anyhow::Result<()> {
    let mut case = AeroelasticCase::load(&args.case)?;
    if let Some(angle) = args.angle_deg {
        case.aero.static_angle_rad = angle.to_radians();
    }
    if let Some(rho) = args.density {
        case.aero.density_kg_m3 = rho;
    }
    args.lattice.apply(&mut case)?;
    let ResolvedStructure::Modal(modes) = case.resolve_structure()? else {
        anyhow::bail!(
            "case {}: the static solution needs an elastic wing (a mode_set or beam structure)",
            args.case.display()
        );
    };
    let speed = args.speed.unwrap_or(case.speeds.from_m_s);
    let config = case.aero_at(speed);
    let options = StaticOptions {
        max_iterations: args.max_iterations,
        ..StaticOptions::default()
    };
    let solution = static_solution(&config, &modes, &options)
        .with_context(|| format!("static solution of {}", case.name))?;
    let q_dyn = solution.dynamic_pressure_pa;
    println!(
        "{} at U = {speed} m/s, rho = {} kg/m^3 (q = {q_dyn:.1} Pa), angle {:.3} deg",
        case.name,
        config.density_kg_m3,
        config.static_angle_rad.to_degrees()
    );
    println!(
        "{:>5} {:>14} {:>12} {:>14} {:>14}",
        "iter", "max |dq|", "contraction", "tip w (m)", "tip twist (deg)"
    );
    let tip = modes.stations_m[modes.stations_m.len() - 1];
    for (k, it) in solution.iterations.iter().enumerate() {
        let (w, theta) = (0..modes.len()).fold((0.0, 0.0), |(w, t), i| {
            let (hi, ti) = modes.shape_at(i, tip);
            (w + it.q[i] * hi, t + it.q[i] * ti)
        });
        let contraction = it
            .contraction
            .map_or("-".to_string(), |c| format!("{c:.5}"));
        println!(
            "{:>5} {:>14.6e} {:>12} {:>14.6} {:>14.5}",
            k + 1,
            it.change,
            contraction,
            w,
            theta.to_degrees()
        );
    }
    match solution.converged_q() {
        Some(q) => println!(
            "converged after {} iterations: q = {q:?}",
            solution.iterations.len()
        ),
        None => {
            let estimate = solution
                .contraction_factor()
                .map_or("unknown".into(), |c| format!("about {:.1} Pa", q_dyn / c));
            println!(
                "NOT converged after {} iterations (contraction factor {:?}): the wing diverges; divergence sets in at {estimate}",
                solution.iterations.len(),
                solution.contraction_factor()
            );
        }
    }
    let rho = config.density_kg_m3;
    let speed_of = |q: f64| (2.0 * q / rho).sqrt();
    match divergence_dynamic_pressure(&config, &modes)? {
        Some(q_d) => println!(
            "divergence (vortex lattice, K^-1 dQ/dq): q_D = {q_d:.1} Pa, U_D = {:.2} m/s",
            speed_of(q_d)
        ),
        None => println!(
            "divergence (vortex lattice): none (no positive real eigenvalue of K^-1 dQ/dq)"
        ),
    }
    let wing = &config.surfaces[0];
    let planform = StripPlanform::thin_airfoil(wing);
    if let Some(q_d) = modal_divergence_pressure(&modes, &planform)? {
        println!(
            "divergence (strip theory, lift slope 2 pi): q_D = {q_d:.1} Pa, U_D = {:.2} m/s",
            speed_of(q_d)
        );
    }
    Ok(())
}
