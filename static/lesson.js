// Mounts the widgets a lesson places: each `[data-widget]` placeholder gets the module of its
// kind, loaded only when the lesson has one (see src/course/widget.rs for the kinds).

import { el } from './ui.js';

const WIDGETS = {
  playground: ['./playground.js', 'mountPlayground'],
  stepper: ['./stepper.js', 'mountStepper'],
  'check-env': ['./check-env.js', 'mountCheckEnv'],
  curves: ['./curves.js', 'mountCurves'],
  evaluate: ['./evaluate.js', 'mountEvaluate'],
  ros2: ['./ros2.js', 'mountRos2'],
  experiment: ['./experiment.js', 'mountExperiment'],
  compare: ['./compare.js', 'mountCompare'],
};

for (const node of document.querySelectorAll('[data-widget]')) {
  const kind = WIDGETS[node.dataset.widget];
  const fail = (message) => {
    node.dataset.mounted = 'failed';
    window.__reforcoErrors?.push(`widget ${node.dataset.widget}: ${message}`);
    node.replaceChildren(el('p', { class: 'form-error', role: 'alert', text: message }));
  };
  if (!kind) {
    fail(`Este tipo de widget (“${node.dataset.widget}”) não existe nesta versão do Reforço.`);
    continue;
  }
  const [path, name] = kind;
  import(path)
    .then((module) => module[name](node))
    .then(() => {
      node.dataset.mounted = 'true';
    })
    .catch((error) => {
      console.error(error);
      fail(`O widget não pôde ser montado: ${error.message}`);
    });
}
