//! check_env (in progress)
