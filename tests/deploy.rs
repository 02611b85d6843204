//! The deployment manifests parse as YAML and hold what operators rely on.

use std::path::Path;

fn docs(file: &str) -> Vec<serde_yaml::Value> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("deploy").join(file);
    let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_yaml::Deserializer::from_str(&text)
        .map(|d| serde::Deserialize::deserialize(d).unwrap_or_else(|e| panic!("{file}: {e}")))
        .collect()
}

#[test]
fn manifests_are_valid_and_consistent() {
    let k = &docs("kustomization.yaml")[0];
    let resources: Vec<String> =
        k["resources"].as_sequence().unwrap().iter().map(|r| r.as_str().unwrap().to_string()).collect();
    for r in &resources {
        for d in docs(r) {
            assert!(
                d["apiVersion"].is_string() && d["kind"].is_string() && d["metadata"]["name"].is_string(),
                "{r}: {d:?}"
            );
        }
    }
    let dep = &docs("deployment.yaml")[0];
    assert_eq!(dep["kind"], "Deployment");
    let c = &dep["spec"]["template"]["spec"]["containers"][0];
    assert_eq!(c["resources"]["limits"]["nvidia.com/gpu"].as_u64(), Some(1));
    for probe in ["startupProbe", "readinessProbe", "livenessProbe"] {
        assert_eq!(c[probe]["grpc"]["port"].as_u64(), Some(50051), "{probe}");
    }
    assert_eq!(c["readinessProbe"]["grpc"]["service"], "relit.v1.Relit");
    let ports: Vec<u64> =
        c["ports"].as_sequence().unwrap().iter().map(|p| p["containerPort"].as_u64().unwrap()).collect();
    assert_eq!(ports, vec![50051, 9464]);
    let hpa = &docs("hpa.yaml")[0];
    assert_eq!(hpa["spec"]["metrics"][0]["pods"]["metric"]["name"], "relit_sessions_active");
    let job = &docs("reference-job.yaml")[0];
    assert_eq!(job["spec"]["completionMode"], "Indexed");
    let n = job["spec"]["completions"].as_u64().unwrap();
    let args = job["spec"]["template"]["spec"]["containers"][0]["args"][0].as_str().unwrap();
    assert!(args.contains(&format!("--shard $JOB_COMPLETION_INDEX/{n}")), "{args}");
    // Every environment variable the Deployment sets is one `relit serve` reads.
    use clap::CommandFactory;
    let cli = relit::cli::Cli::command();
    let serve = cli.find_subcommand("serve").expect("serve");
    let known: Vec<String> =
        serve.get_arguments().filter_map(|a| a.get_env().map(|e| e.to_string_lossy().into_owned())).collect();
    let env = c["env"].as_sequence().unwrap();
    assert!(env.len() >= 8, "{env:?}");
    for e in env {
        let name = e["name"].as_str().unwrap();
        assert!(
            known.iter().any(|k| k == name),
            "deployment sets {name}, which `relit serve` does not read: {known:?}"
        );
    }
    // The server binds 0.0.0.0 there, so it needs its token: the secret is required, never
    // optional (a missing secret must stop the pod, not serve without auth).
    let token = env.iter().find(|e| e["name"] == "RELIT_TOKEN").expect("RELIT_TOKEN is set");
    let secret = &token["valueFrom"]["secretKeyRef"];
    assert_eq!(secret["name"], "relit-auth");
    assert!(secret["optional"].as_bool() != Some(true), "the token secret is required: {secret:?}");
    assert!(env.iter().all(|e| e["name"] != "RELIT_ALLOW_UNAUTHENTICATED"), "the Deployment serves with auth");
    let mounts = c["volumeMounts"].as_sequence().unwrap();
    let job_dir = env.iter().find(|e| e["name"] == "RELIT_JOB_DIR").unwrap()["value"].as_str().unwrap();
    assert!(mounts.iter().any(|m| m["mountPath"] == job_dir), "the job dir is a mounted volume");
    let pm = &docs("podmonitor.yaml")[0];
    assert_eq!(pm["spec"]["podMetricsEndpoints"][0]["port"], "metrics");
}
