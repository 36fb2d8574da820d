//! The built-in models are made by their recipes (`import::recipe`) from
//! the MyoSuite MJCF files in ../shared/data: regenerating each one must
//! give the file in assets/models/ byte for byte.

use std::path::Path;

const DATA: &str = "../shared/data";

fn check(name: &str) {
    if !Path::new(DATA).join("mjcf").is_dir() {
        eprintln!("note: {DATA}/mjcf is absent; skipping the {name} recipe check");
        return;
    }
    let made = myofatigue::import::recipe::build_builtin(name, Path::new(DATA))
        .unwrap_or_else(|e| panic!("{e}"));
    let path = format!("assets/models/{name}.toml");
    let kept = std::fs::read_to_string(&path).expect("read the built-in model");
    if made != kept {
        let dump = Path::new("target/builtin_recipe").join(format!("{name}.toml"));
        let _ = std::fs::create_dir_all("target/builtin_recipe");
        let _ = std::fs::write(&dump, &made);
        eprintln!("the recipe's text is in {}", dump.display());
        let mut shown = 0;
        for (k, (a, b)) in made.lines().zip(kept.lines()).enumerate() {
            if a != b && shown < 10 {
                eprintln!("line {}:\n  recipe: {a}\n  file:   {b}", k + 1);
                shown += 1;
            }
        }
        panic!(
            "{path} differs from what its recipe makes ({} vs {} lines); regenerate it with `myofatigue model build-builtin --data ../shared/data --out assets/models`",
            made.lines().count(),
            kept.lines().count()
        );
    }
}

#[test]
fn arm_recipe_reproduces_the_builtin_arm() {
    check("arm");
}

#[test]
fn trunk_recipe_reproduces_the_builtin_trunk() {
    check("trunk");
}
