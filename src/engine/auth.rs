//! How the web node and the workers prove who they are to the engine (NATS's own options: user
//! and password, token, NKey, `.creds` file) and check that the engine is the school's (TLS with
//! its CA). Secrets come from files or environment variables, never from a flag (a flag shows in
//! `ps`), and never reach a log line or an error: a URL's `user:password@` is taken out of it
//! before the URL is shown anywhere.

use std::path::PathBuf;

/// The engine's password, for `--engine-user` or the URL's user.
pub const ENV_ENGINE_PASSWORD: &str = "REFORCO_ENGINE_PASSWORD";
/// A token the engine's `authorization { token }` accepts.
pub const ENV_ENGINE_TOKEN: &str = "REFORCO_ENGINE_TOKEN";
pub const ENV_ENGINE_USER: &str = "REFORCO_ENGINE_USER";
pub const ENV_ENGINE_CREDS: &str = "REFORCO_ENGINE_CREDS";
pub const ENV_ENGINE_NKEY: &str = "REFORCO_ENGINE_NKEY";
pub const ENV_ENGINE_CA: &str = "REFORCO_ENGINE_CA";

/// The engine's security flags, shared by `serve` and `worker`.
#[derive(clap::Args, Clone, Debug, Default, PartialEq, Eq)]
pub struct EngineAuthArgs {
    /// A NATS credentials file (JWT and NKey seed, as `nsc` makes them) [env: REFORCO_ENGINE_CREDS].
    #[arg(long, value_name = "FILE")]
    pub engine_creds: Option<PathBuf>,
    /// A file holding an NKey seed (`SU…`) [env: REFORCO_ENGINE_NKEY].
    #[arg(long, value_name = "FILE")]
    pub engine_nkey: Option<PathBuf>,
    /// The engine's user name; its password comes from REFORCO_ENGINE_PASSWORD [env: REFORCO_ENGINE_USER].
    #[arg(long, value_name = "NAME")]
    pub engine_user: Option<String>,
    /// The CA certificate (PEM) the engine's TLS certificate must chain to; turns TLS on [env: REFORCO_ENGINE_CA].
    #[arg(long, value_name = "FILE")]
    pub engine_ca: Option<PathBuf>,
}

/// Who this process is to the engine, resolved from the flags, the environment and the URL.
#[derive(Clone, Default, PartialEq, Eq)]
pub struct EngineAuth {
    pub creds: Option<PathBuf>,
    pub nkey: Option<PathBuf>,
    pub user: Option<String>,
    pub password: Option<String>,
    pub token: Option<String>,
    pub ca: Option<PathBuf>,
}

impl std::fmt::Debug for EngineAuth {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EngineAuth")
            .field("creds", &self.creds)
            .field("nkey", &self.nkey)
            .field("user", &self.user)
            .field("password", &self.password.as_ref().map(|_| "(oculta)"))
            .field("token", &self.token.as_ref().map(|_| "(oculto)"))
            .field("ca", &self.ca)
            .finish()
    }
}

impl EngineAuth {
    /// The flags over the environment; `url`'s `user:password@`, if any, moves here and the URL
    /// returned is without it.
    pub fn resolve(
        args: &EngineAuthArgs,
        url: &str,
        env: impl Fn(&str) -> Option<String>,
    ) -> Result<(String, EngineAuth), String> {
        let env = |name: &str| env(name).filter(|v| !v.trim().is_empty());
        let path = |flag: &Option<PathBuf>, name: &str| flag.clone().or_else(|| env(name).map(PathBuf::from));
        let mut auth = EngineAuth {
            creds: path(&args.engine_creds, ENV_ENGINE_CREDS),
            nkey: path(&args.engine_nkey, ENV_ENGINE_NKEY),
            user: args.engine_user.clone().or_else(|| env(ENV_ENGINE_USER)),
            password: env(ENV_ENGINE_PASSWORD),
            token: env(ENV_ENGINE_TOKEN),
            ca: path(&args.engine_ca, ENV_ENGINE_CA),
        };
        let (scheme, rest) = url.split_once("://").unwrap_or(("nats", url));
        let url = match rest.rsplit_once('@') {
            Some((userinfo, host)) => {
                match userinfo.split_once(':') {
                    Some((user, password)) => {
                        auth.user.get_or_insert_with(|| user.to_string());
                        auth.password.get_or_insert_with(|| password.to_string());
                    }
                    None => {
                        auth.user.get_or_insert_with(|| userinfo.to_string());
                    }
                }
                format!("{scheme}://{host}")
            }
            None => url.to_string(),
        };
        for (file, what) in [
            (&auth.creds, "--engine-creds"),
            (&auth.nkey, "--engine-nkey"),
            (&auth.ca, "--engine-ca"),
        ] {
            if let Some(f) = file.as_ref().filter(|f| !f.is_file()) {
                return Err(format!("{what}: o arquivo {} não existe", f.display()));
            }
        }
        if auth.user.is_some() != auth.password.is_some() {
            return Err(format!(
                "para entrar no motor com usuário, dê o usuário (--engine-user ou {ENV_ENGINE_USER}) e a senha \
                 ({ENV_ENGINE_PASSWORD}), os dois"
            ));
        }
        Ok((url, auth))
    }

    /// `options` with this identity and, with a CA, TLS required.
    pub(super) async fn apply(
        &self,
        mut options: async_nats::ConnectOptions,
    ) -> std::io::Result<async_nats::ConnectOptions> {
        if let Some(creds) = &self.creds {
            options = options.credentials_file(creds).await?;
        }
        if let Some(nkey) = &self.nkey {
            let seed = std::fs::read_to_string(nkey)?;
            options = options.nkey(seed.trim().to_string());
        }
        if let (Some(user), Some(password)) = (&self.user, &self.password) {
            options = options.user_and_password(user.clone(), password.clone());
        }
        if let Some(token) = &self.token {
            options = options.token(token.clone());
        }
        if let Some(ca) = &self.ca {
            options = options.add_root_certificates(ca.clone()).require_tls(true);
        }
        Ok(options)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_urls_password_leaves_the_url_and_secrets_come_from_the_environment() {
        let none = |_: &str| None;
        let (url, auth) =
            EngineAuth::resolve(&EngineAuthArgs::default(), "nats://web:s3gr3d0@10.0.0.5:4222", none).unwrap();
        assert_eq!(url, "nats://10.0.0.5:4222");
        assert_eq!(
            (auth.user.as_deref(), auth.password.as_deref()),
            (Some("web"), Some("s3gr3d0"))
        );
        assert!(!format!("{auth:?}").contains("s3gr3d0"));

        let env = |name: &str| match name {
            ENV_ENGINE_USER => Some("worker".to_string()),
            ENV_ENGINE_PASSWORD => Some("outra".to_string()),
            ENV_ENGINE_TOKEN => Some("t0k3n".to_string()),
            _ => None,
        };
        let (url, auth) = EngineAuth::resolve(&EngineAuthArgs::default(), "tls://motor:4222", env).unwrap();
        assert_eq!(url, "tls://motor:4222");
        assert_eq!(
            (auth.user.as_deref(), auth.token.as_deref()),
            (Some("worker"), Some("t0k3n"))
        );

        let only_user = EngineAuthArgs {
            engine_user: Some("web".into()),
            ..Default::default()
        };
        assert!(EngineAuth::resolve(&only_user, "nats://m:4222", none).is_err());
        let missing = EngineAuthArgs {
            engine_creds: Some("/nao/existe.creds".into()),
            ..Default::default()
        };
        assert!(EngineAuth::resolve(&missing, "nats://m:4222", none)
            .unwrap_err()
            .contains("não existe"));
    }
}
