/* hand.c - the hand application and its 1 kHz tick (see hand.h for the tick's steps). */
#include "softgrasp_fw/hand.h"

#include <math.h>
#include <string.h>

#include "port.h"

static void send(sg_hand_t *h, const sg_can_frame_t *f) {
  if (!port_can_send(f)) h->n_can_tx_drop++;
}

static void copy_gains(sg_finger_setpoint_t *dst, const sg_finger_setpoint_t *src) {
  dst->kp_grasp = src->kp_grasp; dst->kd_grasp = src->kd_grasp;
  dst->kp_pos = src->kp_pos; dst->kd_pos = src->kd_pos;
}

void sg_hand_init(sg_hand_t *h, const sg_hand_config_t *cfg, uint32_t now_ms, uint32_t boot_flags) {
  memset(h, 0, sizeof *h);
  h->cfg = cfg;
  sg_sup_init(&h->sup, now_ms, ((boot_flags & SG_BOOT_WATCHDOG_RESET) ? SG_FAULT_WATCHDOG_RESET : 0u) |
                                   ((boot_flags & SG_BOOT_CLOCK_FAULT) ? SG_FAULT_CONFIG : 0u));
  h->finger_mask = (uint8_t)((1u << SG_NUM_FINGERS) - 1u);
  h->tlm_period_ms = cfg->tlm_period_ms;
  h->status_period_ms = cfg->status_period_ms;
  h->last_tlm_ms = h->last_status_ms = h->last_hb_ms = now_ms;
  for (unsigned f = 0; f < SG_NUM_FINGERS; ++f) {
    sg_finger_t *fi = &h->finger[f];
    sg_ft_init(&fi->ft, now_ms);
    sg_dxl_bus_init(&fi->bus);
    fi->sp = cfg->default_gains;
    fi->staged = cfg->default_gains;
    fi->sp.n_H[2] = 1.0f;
  }
}

/* ---- host protocol ------------------------------------------------------------------- */

static bool commit_finger(sg_finger_t *fi) {
  if (fi->staged_point && fi->staged_dir) {
    sg_finger_setpoint_t s = fi->staged;
    const float n2 = sg_dot3(s.n_H, s.n_H);
    if (!(n2 > 0.81f && n2 < 1.21f) || !(s.force_limit_N > 0.0f)) return false; /* |n| in 0.9..1.1 */
    const float k = 1.0f / sqrtf(n2);
    for (int i = 0; i < 3; ++i) s.n_H[i] *= k;
    fi->sp = s;
    fi->sp_valid = true;
    fi->staged_point = fi->staged_dir = false;
  } else {
    copy_gains(&fi->sp, &fi->staged);
  }
  return fi->sp_valid;
}

static void on_command(sg_hand_t *h, const sg_msg_command_t *c, uint32_t now_ms) {
  const uint8_t mask = (uint8_t)(c->finger_mask & ((1u << SG_NUM_FINGERS) - 1u));
  bool ok = mask != 0;
  const sg_mode_t m = h->sup.mode;
  const bool frozen = (m == SG_MODE_HOLD && c->mode == SG_MODE_HOLD); /* HOLD ignores new targets */
  if (c->hold_mode >= SG_HOLD_MODE_COUNT_) ok = false;                 /* not taken: a bad setpoint */
  else if (!frozen) h->hold_mode = c->hold_mode;                        /* committed with the setpoints */
  for (unsigned f = 0; f < SG_NUM_FINGERS; ++f)
    if (mask & (1u << f)) ok = (frozen ? h->finger[f].sp_valid : commit_finger(&h->finger[f])) && ok;
  if (m == SG_MODE_IDLE || m == SG_MODE_RELEASE) h->finger_mask = mask ? mask : h->finger_mask;
  if (c->flags & SG_CMD_FLAG_TARE) {
    if (m == SG_MODE_IDLE)
      for (unsigned f = 0; f < SG_NUM_FINGERS; ++f) sg_ft_tare(&h->finger[f].ft, now_ms);
  }
  const bool changed = sg_sup_command(&h->sup, now_ms, c->mode, ok, c->flags, c->clear_mask);
  if (changed) {
    for (unsigned f = 0; f < SG_NUM_FINGERS; ++f) {
      h->finger[f].pd.backoff_N = 0.0f;
      if (h->sup.mode == SG_MODE_APPROACH) h->finger[f].pd.delta_i_m = 0.0f;
    }
  }
}

void sg_hand_can_rx(sg_hand_t *h, const sg_can_frame_t *f, uint32_t now_ms) {
  if (f->dlc > 8) { h->n_rx_ignored++; return; }
  for (unsigned i = 0; i < SG_NUM_FINGERS; ++i)
    if (sg_ft_on_frame(&h->finger[i].ft, &h->cfg->finger[i].ft, f, now_ms)) return;
  int fi;
  sg_msg_command_t cmd;
  sg_msg_sp_point_t pt;
  sg_msg_sp_dir_t dir;
  sg_msg_gains_t g;
  sg_msg_tlm_cfg_t tc;
  if (sg_unpack_command(f, &cmd)) {
    on_command(h, &cmd, now_ms);
  } else if (f->id == SG_ID_HOST_HB && f->dlc == SG_DLC_HOST_HB) {
    sg_sup_host_hb(&h->sup, now_ms);
  } else if (sg_unpack_tlm_cfg(f, &tc)) {
    h->tlm_period_ms = tc.tlm_period_ms;
    h->status_period_ms = tc.status_period_ms;
  } else if ((fi = sg_unpack_sp_point(f, &pt)) >= 0) {
    sg_finger_setpoint_t *s = &h->finger[fi].staged;
    memcpy(s->p_HC_m, pt.p_HC_m, sizeof s->p_HC_m);
    s->target_is_force = pt.target_is_force;
    if (pt.target_is_force) { s->force_N = pt.target; s->delta_pen_m = 0.0f; }
    else { s->delta_pen_m = pt.target; s->force_N = 0.0f; }
    h->finger[fi].staged_point = true;
  } else if ((fi = sg_unpack_sp_dir(f, &dir)) >= 0) {
    sg_finger_setpoint_t *s = &h->finger[fi].staged;
    memcpy(s->n_H, dir.n_H, sizeof s->n_H);
    s->force_limit_N = dir.force_limit_N;
    h->finger[fi].staged_dir = true;
  } else if ((fi = sg_unpack_gains(f, &g)) >= 0) {
    sg_finger_setpoint_t *s = &h->finger[fi].staged;
    s->kp_grasp = g.kp_grasp_N_per_m; s->kd_grasp = g.kd_grasp_Ns_per_m;
    s->kp_pos = g.kp_pos_N_per_m; s->kd_pos = g.kd_pos_Ns_per_m;
  } else {
    h->n_rx_ignored++;
  }
}

void sg_hand_servo_rx(sg_hand_t *h, uint8_t finger, const uint8_t *bytes, size_t n) {
  if (finger >= SG_NUM_FINGERS) return;
  sg_dxl_bus_rx(&h->finger[finger].bus, &h->cfg->finger[finger].bus, bytes, n);
}

void sg_hand_can_event(sg_hand_t *h, uint32_t events) {
  if (events & SG_CAN_EVENT_BUS_OFF) sg_sup_raise(&h->sup, SG_FAULT_CAN_BUS_OFF, 0);
}

/* ---- control --------------------------------------------------------------------------- */

static void sense(sg_hand_t *h, unsigned f) {
  const sg_finger_cfg_t *fc = &h->cfg->finger[f];
  sg_finger_t *fi = &h->finger[f];
  for (unsigned j = 0; j < SG_JOINTS_PER_FINGER; ++j)
    if (fi->bus.servo[j].valid) fi->q_rad[j] = sg_servo_units_to_rad(&fc->servo[j], fi->bus.servo[j].position_units);
  sg_fk(&fc->chain, fi->q_rad, &fi->fk);
  if (fi->have_prev) {
    const float a = h->sup.mode == SG_MODE_HOLD ? h->cfg->hold_velocity_alpha : h->cfg->velocity_alpha;
    for (int i = 0; i < 3; ++i)
      fi->v_HT_mps[i] = (1.0f - a) * fi->v_HT_mps[i] + a * (fi->fk.p_HT_m[i] - fi->p_prev_m[i]) / SG_TICK_S;
  }
  memcpy(fi->p_prev_m, fi->fk.p_HT_m, sizeof fi->p_prev_m);
  fi->have_prev = true;
  if (fi->ft.fresh) {
    float R_HS[3][3];
    sg_mat3_mul(fi->fk.R_HT, fc->chain.R_TS, R_HS);
    sg_mat3_vec(R_HS, &fi->ft.wrench_S[0], fi->f_H_N);
    sg_mat3_vec(R_HS, &fi->ft.wrench_S[3], fi->t_H_Nm);
    fi->ft.fresh = false;
  }
  fi->fn_N = -sg_dot3(fi->sp.n_H, fi->f_H_N);
}

static void limp(sg_finger_t *fi) {
  for (unsigned j = 0; j < SG_JOINTS_PER_FINGER; ++j) {
    fi->goal[j] = fi->bus.servo[j].position_units;
    fi->limit[j] = 0;
    fi->tau_Nm[j] = 0.0f;
  }
}

static void control(sg_hand_t *h, unsigned f) {
  const sg_hand_config_t *cfg = h->cfg;
  const sg_finger_cfg_t *fc = &cfg->finger[f];
  sg_finger_t *fi = &h->finger[f];
  const sg_mode_t m = h->sup.mode;
  if (m != SG_MODE_HOLD) sg_pd_unlock(&fi->pd);
  if (!(h->finger_mask & (1u << f)) || m == SG_MODE_IDLE) { limp(fi); return; }
  if (m == SG_MODE_RELEASE) {
    for (unsigned j = 0; j < SG_JOINTS_PER_FINGER; ++j) {
      const sg_servo_cmd_t c = sg_servo_position(&fc->servo[j], fc->q_open_rad[j], cfg->release_torque_fraction);
      fi->goal[j] = c.goal_units; fi->limit[j] = c.torque_limit_units; fi->tau_Nm[j] = 0.0f;
    }
    return;
  }
  if (m == SG_MODE_APPROACH)
    sg_pd_approach(&cfg->pd, &fi->sp, &fi->pd, fi->fk.p_HT_m, fi->v_HT_mps, fi->fn_N, SG_TICK_S, &fi->pd_out);
  else if (m == SG_MODE_HOLD)
    sg_pd_hold(&cfg->pd, &fi->sp, &fi->pd, h->hold_mode, fi->fk.p_HT_m, fi->v_HT_mps, fi->fn_N, SG_TICK_S, &fi->pd_out);
  else
    sg_pd_grasp(&cfg->pd, &fi->sp, &fi->pd, fi->fk.p_HT_m, fi->v_HT_mps, fi->fn_N, SG_TICK_S, &fi->pd_out);
  fi->limited_since_tlm = fi->limited_since_tlm || fi->pd_out.limited;  /* a clamp between two frames is still told */
  sg_jacobian_transpose(&fi->fk, fc->chain.n_joints, fi->pd_out.F_H_N, fi->tau_Nm);
  for (unsigned j = 0; j < SG_JOINTS_PER_FINGER; ++j) {
    const sg_servo_cmd_t c = sg_servo_from_torque(&fc->servo[j], fi->q_rad[j], fi->tau_Nm[j],
                                                  fc->chain.joint[j].q_min, fc->chain.joint[j].q_max);
    fi->goal[j] = c.goal_units; fi->limit[j] = c.torque_limit_units;
  }
}

static void report_transitions(sg_hand_t *h, uint32_t now_ms) {
  sg_can_frame_t fr;
  sg_msg_status_t st;
  while (sg_sup_pop_event(&h->sup, &st)) {
    sg_pack_status(&st, &fr);
    send(h, &fr);
    h->last_status_ms = now_ms;
  }
}

static void telemetry(sg_hand_t *h, uint32_t now_ms) {
  sg_can_frame_t fr;
  sg_msg_status_t st;
  report_transitions(h, now_ms);
  if (h->status_period_ms && (uint32_t)(now_ms - h->last_status_ms) >= h->status_period_ms) {
    sg_sup_status(&h->sup, &st);
    sg_pack_status(&st, &fr);
    send(h, &fr);
    h->last_status_ms = now_ms;
  }
  if ((uint32_t)(now_ms - h->last_hb_ms) >= h->cfg->hb_period_ms) {
    sg_pack_hand_hb(h->hb_counter++, (uint8_t)h->sup.mode, (uint16_t)h->sup.faults, &fr);
    send(h, &fr);
    h->last_hb_ms = now_ms;
  }
  if (h->tlm_period_ms && (uint32_t)(now_ms - h->last_tlm_ms) >= h->tlm_period_ms) {
    h->last_tlm_ms = now_ms;
    for (unsigned f = 0; f < SG_NUM_FINGERS; ++f) {
      sg_finger_t *fi = &h->finger[f];
      sg_msg_tlm_joints_t tj;
      memcpy(tj.q_rad, fi->q_rad, sizeof tj.q_rad);
      tj.flags = (uint8_t)((fi->pd_out.s_contact > 0.5f ? SG_TLM_FLAG_CONTACT : 0u) |
                           (sg_ft_ready(&fi->ft) ? SG_TLM_FLAG_SENSOR_OK : 0u) |
                           (sg_dxl_bus_positions_valid(&fi->bus) ? SG_TLM_FLAG_SERVOS_OK : 0u) |
                           (fi->pd.locked ? SG_TLM_FLAG_LOCKED : 0u) |
                           (fi->limited_since_tlm ? SG_TLM_FLAG_FORCE_LIMITED : 0u));
      fi->limited_since_tlm = false;
      tj.contact_step = fi->pd_out.s_contact;
      sg_pack_tlm_joints((uint8_t)f, &tj, &fr); send(h, &fr);
      sg_pack_tlm_force((uint8_t)f, fi->f_H_N, fi->fn_N, &fr); send(h, &fr);
      sg_pack_tlm_torque((uint8_t)f, fi->t_H_Nm, &fr); send(h, &fr);
    }
  }
}

void sg_hand_tick(sg_hand_t *h, uint32_t now_ms) {
  const sg_hand_config_t *cfg = h->cfg;
  if (h->ticked && (uint32_t)(now_ms - h->last_tick_ms) > cfg->overrun_ms) sg_sup_raise(&h->sup, SG_FAULT_LOOP_OVERRUN, 0);
  h->ticked = true;
  h->last_tick_ms = now_ms;
  uint8_t ready = 0;
  for (unsigned f = 0; f < SG_NUM_FINGERS; ++f) {
    sg_finger_t *fi = &h->finger[f];
    const uint8_t bit = (uint8_t)(1u << f);
    if (sg_ft_is_silent(&fi->ft, &cfg->finger[f].ft, now_ms)) fi->ft.faults |= SG_FAULT_FT_SILENT;
    sg_sup_raise(&h->sup, fi->ft.faults | fi->bus.faults, (fi->ft.faults | fi->bus.faults) ? bit : 0u);
    fi->ft.faults = 0;
    fi->bus.faults = 0;
    if (sg_ft_ready(&fi->ft) && sg_dxl_bus_positions_valid(&fi->bus)) ready |= bit;
    sense(h, f);
    if (h->finger_mask & bit) sg_sup_force(&h->sup, &cfg->sup, f, fi->fn_N, fi->sp.force_limit_N, now_ms);
  }
  h->sup.ready = ready;
  sg_sup_tick(&h->sup, &cfg->sup, now_ms);
  report_transitions(h, now_ms); /* first on the bus in this tick */
  const uint8_t period = cfg->ft_poll_period_ticks < SG_NUM_FINGERS ? (uint8_t)SG_NUM_FINGERS : cfg->ft_poll_period_ticks;
  for (unsigned f = 0; f < SG_NUM_FINGERS; ++f) {
    sg_finger_t *fi = &h->finger[f];
    control(h, f);
    if (cfg->servo_period_ticks <= 1 || h->tick_count % cfg->servo_period_ticks == 0) {
      uint8_t buf[SG_DXL_TX_MAX];
      const size_t n = sg_dxl_bus_tick(&fi->bus, &cfg->finger[f].bus, now_ms, true, fi->goal, fi->limit, buf, sizeof buf);
      if (n && !port_servo_send((uint8_t)f, buf, n)) h->n_servo_tx_busy++;
    }
    const bool running = fi->ft.phase == SG_FT_RUN || fi->ft.phase == SG_FT_TARE;
    sg_can_frame_t fr;
    if ((!running || h->tick_count % period == f) && sg_ft_poll(&fi->ft, &cfg->finger[f].ft, now_ms, &fr)) send(h, &fr);
  }
  telemetry(h, now_ms);
  h->tick_count++;
  port_watchdog_kick();
}
