# RoboAlcancaObjetivo, o ambiente da Parte 3.2 do módulo, sem a classe:
# cada método virou uma função que recebe self. Uma correção: o sorteio usa
# self.np_random (semeado por reset(seed)), não o np.random global.

def __init__(self):
    # Ações: [vel_linear, vel_angular]
    self.action_space = spaces.Box(
        low=np.array([-1.0, -1.0]),
        high=np.array([1.0, 1.0]),
        dtype=np.float32
    )

    # Observações: [x, y, theta, goal_x, goal_y]
    self.observation_space = spaces.Box(
        low=np.array([-10, -10, -np.pi, -10, -10]),
        high=np.array([10, 10, np.pi, 10, 10]),
        dtype=np.float32
    )

    # Parâmetros
    self.max_steps = 200
    self.goal_threshold = 0.3  # Distância para considerar "alcançado"

    # Estado
    self.pos = np.array([0.0, 0.0])  # [x, y]
    self.theta = 0.0
    self.goal = np.array([5.0, 5.0])
    self.steps = 0


def reset(self, seed=None, options=None):
    # Posição inicial aleatória
    self.pos = self.np_random.uniform(-2, 2, size=2)
    self.theta = self.np_random.uniform(-np.pi, np.pi)

    # Objetivo aleatório
    self.goal = self.np_random.uniform(3, 7, size=2)

    self.steps = 0

    return _get_obs(self), {}


def _get_obs(self):
    """Retorna observação atual"""
    return np.array([
        self.pos[0],
        self.pos[1],
        self.theta,
        self.goal[0],
        self.goal[1]
    ], dtype=np.float32)


def step(self, action):
    # Extrai ações
    vel_linear = action[0] * 0.5  # Max 0.5 m/s
    vel_angular = action[1] * 1.0  # Max 1.0 rad/s

    # Atualiza posição (cinemática diferencial)
    dt = 0.1
    self.pos[0] += vel_linear * np.cos(self.theta) * dt
    self.pos[1] += vel_linear * np.sin(self.theta) * dt
    self.theta += vel_angular * dt

    # Normaliza theta para [-pi, pi]
    self.theta = np.arctan2(np.sin(self.theta), np.cos(self.theta))

    self.steps += 1

    # Calcula distância até objetivo
    distancia = np.linalg.norm(self.pos - self.goal)

    # Calcula recompensa
    reward = -distancia  # Quanto mais longe, pior

    # Bônus se alcançou
    terminated = False
    if distancia < self.goal_threshold:
        reward += 100.0
        terminated = True

    # Penalidade se saiu do mapa
    if np.any(np.abs(self.pos) > 10):
        reward -= 50.0
        terminated = True

    # Trunca se passou do limite de steps
    truncated = self.steps >= self.max_steps

    # Pequena penalidade por timestep (incentiva velocidade)
    reward -= 0.1

    return _get_obs(self), reward, terminated, truncated, {"is_success": distancia < self.goal_threshold}
