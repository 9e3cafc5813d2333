//! `render_report_gifs` on a results folder laid out as the experiment writes it.

mod common;

use std::fs;

use common::decode_gif;
use optim::{CellRule, GridArchive};
use vsr_render::{render_report_gifs, RenderError, RenderOptions};

const GAIT: &str = "[0.8708,0.7708,0.1789,0.0995,0.4145]";
const OTHER: &str = "[0.5,0.5,0.5,0.5,0.5]";

fn checkpoint(
    alg: &str,
    terrain_idx: usize,
    terrain: &str,
    trial: u32,
    fitness: f64,
    genes: &str,
) -> String {
    // the fields of experiment::protocol::RunRecord (more of them are ignored)
    format!(
        r#"{{"spec":{{"algorithm":"{alg}","terrain":{terrain_idx},"trial":{trial}}},"train_terrain":"{terrain}","seed":1,"train_fitness":{fitness},"best_genome":{genes},"transfers":[],"convergence":[],"failed_evaluations":0}}"#
    )
}

fn opts() -> RenderOptions {
    RenderOptions {
        fps: 10.0,
        ..RenderOptions::default()
    }
}

#[test]
fn one_gif_per_algorithm_and_terrain_of_the_best_trial() {
    let dir = tempfile::tempdir().unwrap();
    let r = dir.path();
    fs::write(
        r.join("config.toml"),
        "name = \"t\"\nepisode_s = 1.5\nterrains = [\"flat\", \"triangles:period=2,height=0.3\"]\n",
    )
    .unwrap();
    let c = r.join("checkpoints");
    fs::create_dir_all(&c).unwrap();
    let t2 = "triangles:period=2,height=0.3";
    for (name, text) in [
        (
            "map-elites__00-flat__000.json",
            checkpoint("map-elites", 0, "flat", 0, 0.5, OTHER),
        ),
        (
            "map-elites__00-flat__001.json",
            checkpoint("map-elites", 0, "flat", 1, 0.9, GAIT),
        ),
        (
            "cma-es__01-x__000.json",
            checkpoint("cma-es", 1, t2, 0, 0.7, GAIT),
        ),
    ] {
        fs::write(c.join(name), text).unwrap();
    }
    let written = render_report_gifs(r, &opts()).unwrap();
    assert_eq!(written.len(), 2);
    let me = written
        .iter()
        .find(|g| g.algorithm == "map-elites")
        .unwrap();
    assert_eq!(
        (me.trial, me.fitness, me.terrain.as_str()),
        (1, 0.9, "flat")
    );
    assert_eq!(me.path, r.join("figures/gait_map-elites_flat.gif"));
    let cma = written.iter().find(|g| g.algorithm == "cma-es").unwrap();
    assert_eq!(
        cma.path,
        r.join("figures/gait_cma-es_triangles_period_2_height_0_3.gif")
    );
    for g in &written {
        let gif = decode_gif(&fs::read(&g.path).unwrap());
        // config.toml's 1.5-s episodes at 10 fps
        assert_eq!(gif.frames.len(), 15, "{}", g.path.display());
        assert_eq!((gif.width, gif.height), (320, 200));
    }
}

#[test]
fn archives_stand_in_for_missing_checkpoints() {
    let dir = tempfile::tempdir().unwrap();
    let r = dir.path();
    fs::write(
        r.join("config.toml"),
        "episode_s = 1.0\nterrains = [\"spiky\"]\n",
    )
    .unwrap();
    let a_dir = r.join("archives");
    fs::create_dir_all(&a_dir).unwrap();
    let mut a = GridArchive::new(&[10, 10], &[(0.0, 1.0), (0.0, 1.0)], CellRule::Qdpy).unwrap();
    a.add(
        &[0.8708, 0.7708, 0.1789, 0.0995, 0.4145],
        0.8,
        &[0.1, 0.1],
        0,
    )
    .unwrap();
    a.add(&[0.5, 0.5, 0.5, 0.5, 0.5], 0.2, &[0.9, 0.9], 1)
        .unwrap();
    fs::write(a_dir.join("map-elites__spiky__000.json"), a.to_json()).unwrap();
    let written = render_report_gifs(r, &opts()).unwrap();
    assert_eq!(written.len(), 1);
    assert_eq!(written[0].terrain, "spiky");
    assert_eq!(written[0].fitness, 0.8);
    assert_eq!(
        written[0].genome,
        vec![0.8708, 0.7708, 0.1789, 0.0995, 0.4145]
    );
    let gif = decode_gif(&fs::read(r.join("figures/gait_map-elites_spiky.gif")).unwrap());
    assert_eq!(gif.frames.len(), 10);
}

#[test]
fn an_empty_or_broken_results_folder_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    assert!(matches!(
        render_report_gifs(dir.path(), &opts()),
        Err(RenderError::Results { .. })
    ));
    let c = dir.path().join("checkpoints");
    fs::create_dir_all(&c).unwrap();
    fs::write(c.join("x.json"), "{not json").unwrap();
    assert!(matches!(
        render_report_gifs(dir.path(), &opts()),
        Err(RenderError::Results { .. })
    ));
}
