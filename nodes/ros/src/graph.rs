//! What the DDS graph tells about ROS services.

use std::collections::BTreeSet;

use ros2_client::Context;

/// ROS names of every service with a discovered server (a reader on `rq/<name>Request`) whose
/// name satisfies `keep`, sorted.
pub fn discovered_services(context: &Context, keep: impl Fn(&str) -> bool) -> Vec<String> {
    let names: BTreeSet<String> = context
        .domain_participant()
        .discovered_readers()
        .iter()
        .filter_map(|r| {
            let t = &r.subscription_topic_data.topic_name;
            t.strip_prefix("rq")
                .and_then(|s| s.strip_suffix("Request"))
                .filter(|s| s.starts_with('/'))
                .map(str::to_string)
        })
        .filter(|n| keep(n))
        .collect();
    names.into_iter().collect()
}

/// True if the graph shows a server for `service` (ROS name): a reader on `rq<name>Request` and
/// a writer on `rr<name>Reply`.
pub fn service_server_present(context: &Context, service: &str) -> bool {
    let dp = context.domain_participant();
    let rq = format!("rq{service}Request");
    let rr = format!("rr{service}Reply");
    dp.discovered_readers()
        .iter()
        .any(|r| r.subscription_topic_data.topic_name == rq)
        && dp
            .discovered_writers()
            .iter()
            .any(|w| w.publication_topic_data.topic_name == rr)
}

/// True if `name` is `<prefix><one path segment><suffix>`, e.g. `/vsr/sim_*/evaluate`.
pub fn matches_one_segment(name: &str, prefix: &str, suffix: &str) -> bool {
    name.strip_prefix(prefix)
        .and_then(|s| s.strip_suffix(suffix))
        .is_some_and(|mid| !mid.is_empty() && !mid.contains('/'))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_pattern() {
        assert!(matches_one_segment(
            "/vsr/sim_1/evaluate",
            "/vsr/sim_",
            "/evaluate"
        ));
        assert!(matches_one_segment(
            "/vsr/sim_a7/evaluate",
            "/vsr/sim_",
            "/evaluate"
        ));
        assert!(!matches_one_segment(
            "/vsr/sim_/evaluate",
            "/vsr/sim_",
            "/evaluate"
        ));
        assert!(!matches_one_segment(
            "/vsr/sim_1/x/evaluate",
            "/vsr/sim_",
            "/evaluate"
        ));
        assert!(!matches_one_segment(
            "/vsr/optimiser/optimise",
            "/vsr/sim_",
            "/evaluate"
        ));
    }
}
