//! Hints printed after an error or a warning: what to give on the command
//! line so that the command succeeds.

use myofatigue::recruitment::RecruitmentError;

/// `--supported` with the coordinates already given and those the muscles
/// cannot balance, as a sentence.
pub fn supported_hint(unbalanced: &[String], already: &[String]) -> String {
    let mut list: Vec<&str> = already
        .iter()
        .map(|s| s.trim())
        .filter(|s| !s.is_empty())
        .collect();
    for name in unbalanced {
        if !list.contains(&name.as_str()) {
            list.push(name);
        }
    }
    if unbalanced.is_empty() {
        return "A pose (--pose) or --supported with the coordinates a rig holds may make them balanceable.".into();
    }
    format!(
        "Coordinates the muscles cannot balance: {}; give --supported {} to let the rig hold them.",
        unbalanced.join(", "),
        list.join(",")
    )
}

/// The hint for an error whose causes include a recruitment that could not
/// balance a coordinate.
pub fn recruitment_hint(err: &anyhow::Error) -> Option<String> {
    err.chain().find_map(|cause| {
        match cause.downcast_ref::<RecruitmentError>()? {
            RecruitmentError::Unbalanceable { coordinate, .. } => Some(format!(
                "if a rig holds coordinate '{coordinate}' (or no muscle spans it), add it to --supported (e.g. --supported {coordinate}); `myofatigue model info MODEL` lists the coordinates no muscle spans"
            )),
            _ => None,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hint lists the given supports first, then the unbalanced ones,
    /// each once.
    #[test]
    fn supported_hint_joins_given_and_unbalanced() {
        let h = supported_hint(
            &["cmc_flexion".into(), "a".into()],
            &["a".into(), " ".into()],
        );
        assert!(h.contains("--supported a,cmc_flexion "), "{h}");
        let e = anyhow::Error::new(RecruitmentError::Unbalanceable {
            coordinate: "wrist".into(),
            required_n_m: 1.0,
            detail: String::new(),
        })
        .context("stepping");
        assert!(recruitment_hint(&e).is_some_and(|h| h.contains("--supported wrist")));
        assert!(recruitment_hint(&anyhow::anyhow!("other")).is_none());
    }
}
