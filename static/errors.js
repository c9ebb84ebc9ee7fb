// Every script error of the page, for people (the console) and for the browser tests: uncaught
// errors, rejected promises nobody handled, scripts or modules that failed to load, and whatever
// the Content-Security-Policy blocked. A classic script, loaded first, so that it sees them all.

window.__reforcoErrors = [];
addEventListener(
  'error',
  (e) => {
    const what = e.target && e.target !== window ? `falhou ao carregar ${e.target.src || e.target.href || e.target.tagName}` : `${e.message} (${e.filename}:${e.lineno})`;
    window.__reforcoErrors.push(what);
  },
  true,
);
addEventListener('unhandledrejection', (e) => window.__reforcoErrors.push(`promessa rejeitada: ${(e.reason && e.reason.message) || e.reason}`));
addEventListener('securitypolicyviolation', (e) =>
  window.__reforcoErrors.push(`CSP bloqueou ${e.blockedURI || 'inline'} (${e.violatedDirective}) em ${e.sourceFile || ''}:${e.lineNumber || ''}`),
);
