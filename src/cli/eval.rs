//! `wireart eval MODEL NETWORK [--json]`: multi-view silhouette IoU (6 views at 15°
//! elevation, mean and standard deviation), Hu-moment distance (Yeh et al. Eq. 13), wire
//! count (`paths` decomposition, and the Euler bound) and total length. Wires are drawn with a radius of 0.5 % of the image
//! side, i.e. proportional to the view size (see `wireart::eval`).

use super::exit::Classified;
use super::Ctx;
use std::path::PathBuf;
use wireart::eval::{evaluate, EvalOptions};
use wireart::WireNetwork;

/// Arguments of `wireart eval`.
#[derive(clap::Args)]
pub struct Args {
    /// The model (OBJ or STL).
    model: PathBuf,
    /// The wire network (`.json` or `.obj`).
    network: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    pub threads: super::threads::ThreadsArg,
}

/// Run `wireart eval`.
pub fn run(args: Args, _ctx: Ctx) -> anyhow::Result<()> {
    let mesh = wireart::mesh::load(&args.model).classified()?.mesh;
    let net = WireNetwork::read(&args.network).classified()?;
    let name = args.model.display().to_string();
    let r = evaluate(&mesh, &net, &name, &EvalOptions::default()).classified()?;
    if args.json {
        let mut v = serde_json::to_value(&r)?;
        if let Some(o) = v.as_object_mut() {
            o.insert("model".into(), name.clone().into());
            o.insert("network".into(), args.network.display().to_string().into());
        }
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        let views: Vec<String> = r.iou_views.iter().map(|x| format!("{x:.3}")).collect();
        println!("model         {name}");
        println!("network       {}", args.network.display());
        println!(
            "IoU           mean {:.4}  std {:.4}  (views {})",
            r.iou_mean,
            r.iou_std,
            views.join(" ")
        );
        println!("Hu distance   {:.4}", r.hu_distance);
        println!(
            "wires         {} (Euler bound {})",
            r.wires, r.wires_euler_bound
        );
        println!("curves        {}", r.curves);
        println!("nodes         {}", r.nodes);
        println!("total length  {:.4}", r.total_length);
    }
    Ok(())
}
