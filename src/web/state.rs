//! What every handler can reach: the settings and the data computed once at start-up.
//! Cheap to clone (everything is behind `Arc`).

use std::sync::Arc;

use super::auth::Secrets;
use super::configuration::Settings;
use super::experiments::Experiments;
use super::grader::Grader;
use super::jobs_service::JobsService;
use super::rate_limit::RateLimits;
use super::routes::envs::EnvCatalog;
use super::sessions::{PolicyCache, Sessions};
use crate::course::Course;
use crate::engine::Engine;

#[derive(Clone)]
pub struct AppState {
    pub settings: Arc<Settings>,
    /// The envs, their spaces, presets and hyperparameter table (`GET /api/envs`).
    pub envs: Arc<EnvCatalog>,
    /// The store, the worker pool and the store writer.
    pub jobs: Arc<JobsService>,
    /// Starts the experiments' runs as their owners get room for them.
    pub experiments: Arc<Experiments>,
    /// The lessons, loaded and checked at start-up.
    pub course: Arc<Course>,
    /// Envs stepped one request at a time (the stepper, the ROS 2 view).
    pub sessions: Arc<Sessions>,
    /// Trained policies loaded for sessions.
    pub policies: Arc<PolicyCache>,
    /// The grading secret, the resume codes' pepper and the instructor token's hash.
    pub auth: Arc<Secrets>,
    /// Evaluates students' models on held-out seeds; gathers what grades rest on.
    pub grader: Arc<Grader>,
    /// Joining, job creation, evaluation and grading, each at most so often.
    pub rate_limits: Arc<RateLimits>,
    /// The URL every link to this server that leaves it starts with (certificates, Open Badges):
    /// `--public-url`, else the address the server listens on when it names one interface; `None`
    /// when it listens on every interface without `--public-url`, where no address is known to be
    /// the one students reach. Never the request's `Host`, which the client writes.
    pub public_url: Option<Arc<str>>,
    /// The stored runs of ended jobs being sent to viewers now, one copy per job.
    pub replays: Arc<super::routes::stream::StoredReplays>,
}

impl AppState {
    /// The state for `settings`: loads the lessons, builds each env once to read its spaces, opens
    /// the store (recovering from a crash), starts the worker pool (handing jobs to `engine`'s
    /// workers when there is one) and the experiments' service.
    /// Call from within the tokio runtime.
    pub fn new(
        settings: Settings,
        engine: Option<Engine>,
        local_addr: std::net::SocketAddr,
    ) -> Result<Self, super::startup::StartupError> {
        let course = Arc::new(Course::load()?);
        let envs = Arc::new(EnvCatalog::build()?);
        let jobs = Arc::new(JobsService::start(
            &settings.data_dir,
            settings.workers,
            settings.limits.clone(),
            settings.disk.clone(),
            settings.retention.clone(),
            engine,
        )?);
        let store = jobs.open_store(&settings.data_dir)?;
        let (auth, made) = Secrets::load(&store, settings.instructor_token.as_deref())?;
        if let Some(token) = made {
            // Printed once: only its hash is stored, so this is the one time anyone can read it.
            eprintln!(
                "\nToken do instrutor (guarde-o agora: ele não será mostrado de novo):\n\n    {token}\n\n\
                 Entre com ele em /instrutor. Para escolher outro, inicie com --instructor-token.\n"
            );
        }
        let auth = Arc::new(auth);
        let public_url = match &settings.public_url {
            Some(url) => Some(url.as_str().into()),
            None if local_addr.ip().is_unspecified() => {
                eprintln!(
                    "\nAviso: o servidor escuta em todas as interfaces ({local_addr}) sem --public-url; os certificados \
                     só serão emitidos quando ele for iniciado com --public-url <o endereço que os alunos abrem>.\n"
                );
                None
            }
            None => Some(format!("http://{local_addr}").into()),
        };
        Ok(Self {
            public_url,
            grader: Grader::start(jobs.clone(), auth.clone()),
            rate_limits: Arc::new(RateLimits::new(&settings.rate_limits)),
            auth,
            settings: Arc::new(settings),
            envs,
            experiments: Experiments::start(jobs.clone()),
            jobs,
            course,
            sessions: Arc::default(),
            policies: Arc::default(),
            replays: Arc::default(),
        })
    }
}
