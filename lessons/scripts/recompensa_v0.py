# A observação e a recompensa do ReachGoal-v0 (o RoboAlcancaObjetivo do módulo),
# sobre o robô, a arena e os objetivos do ReachGoal. Com elas, o PPO não aprende:
# mude observation() e reward() até ele aprender.
#
# state e next_state têm: x, y, theta, goal_x, goal_y, distance, reached,
# out_of_arena, steps, goal_radius, arena. action = [a0, a1].

observation_space = spaces.Box(
    low=np.array([-10, -10, -np.pi, -10, -10]),
    high=np.array([10, 10, np.pi, 10, 10]),
    dtype=np.float32
)


def observation(state):
    return np.array([state.x, state.y, state.theta, state.goal_x, state.goal_y], dtype=np.float32)


def reward(state, action, next_state):
    r = -next_state.distance        # quanto mais longe, pior
    if next_state.reached:
        r += 100.0                  # bônus ao alcançar
    if next_state.out_of_arena:
        r -= 50.0                   # penalidade ao sair do mapa
    return r - 0.1                  # pequena penalidade por passo


def terminated(state):
    return state.reached or state.out_of_arena
