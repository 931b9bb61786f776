/* ----------------------------------------------------------------------
   liggghts-sinter: input-script syntax of a piecewise-linear program, shared
   by fix sinter/temperature and fix sinter/press:
     [units si|process] start X0 SEGMENT ...   SEGMENT = ramp X rate R | ramp X time t | hold t
     [units si|process] file PATH              lines "time value", # comments, time 0 first
   units si (default): s, K or Pa, per s. units process: min, degC or MPa, per min (A31);
   files then hold "time_min T_C" or "time_min p_MPa" lines. A follower of a schedule (fix
   sinter/press clock ID) may also hold to the start of the schedule's stage K: hold stage K.
   Values are converted to SI on reading. Errors raise one ERROR line naming the fix, and for
   files the line number.
------------------------------------------------------------------------- */

#ifndef LIGGGHTS_SINTER_PROGRAM_ARGS_H
#define LIGGGHTS_SINTER_PROGRAM_ARGS_H

#include "error.h"
#include "piecewise_program.h"
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace LIGGGHTS_SINTER {

// strict number: "<fix>: <what> expects a number, got '<s>'"
inline double parse_number(LAMMPS_NS::Error *error, const char *fix, const char *s, const char *what)
{
  char *end = NULL;
  const double v = strtod(s, &end);
  if (end == s || *end != '\0' || !std::isfinite(v)) {
    char msg[256];
    snprintf(msg, sizeof(msg), "%s: %s expects a number, got '%s'", fix, what, s);
    error->all(FLERR, msg);
  }
  return v;
}

// Units of a program as written: SI value = scale * v + offset, SI time = time_unit * t
struct ProgramUnits {
  double scale, offset, time_unit;
  const char *file_columns;   // what a file line holds, for messages
};

inline ProgramUnits si_units(const char *value_unit)
{
  ProgramUnits u = {1.0, 0.0, 1.0, value_unit[0] == 'K' ? "time_s T_K" : "time_s p_Pa"};
  return u;
}

// process units of a temperature (degC, K/min, min) or pressure (MPa, MPa/min, min) program
inline ProgramUnits process_units(bool temperature)
{
  ProgramUnits u = {temperature ? 1.0 : 1e6, temperature ? 273.15 : 0.0, 60.0,
                    temperature ? "time_min T_C" : "time_min p_MPa"};
  return u;
}

inline void raise_if(LAMMPS_NS::Error *error, const char *fix, const std::string &msg)
{
  if (!msg.empty()) error->all(FLERR, (std::string(fix) + ": " + msg).c_str());
}

inline void read_program_file(LAMMPS_NS::Error *error, const char *fix, const char *path,
                              const ProgramUnits &u, SinterLaw::PiecewiseLinearProgram &program)
{
  FILE *fp = fopen(path, "r");
  if (!fp) {
    char msg[512];
    snprintf(msg, sizeof(msg), "%s: cannot open program file '%s'", fix, path);
    error->all(FLERR, msg);
  }
  char line[1024];
  int lineno = 0;
  while (fgets(line, sizeof(line), fp)) {
    ++lineno;
    char *hash = strchr(line, '#');
    if (hash) *hash = '\0';
    if (strspn(line, " \t\r\n") == strlen(line)) continue;   // blank or comment line
    double t, x;
    char extra[2];
    const int n = sscanf(line, "%lf %lf %1s", &t, &x, extra);
    const std::string err = n == 2 ? program.add_point(u.time_unit * t, u.scale * x + u.offset)
                                   : std::string("expected two numbers '") + u.file_columns + "'";
    if (!err.empty()) {
      fclose(fp);
      char msg[700];
      snprintf(msg, sizeof(msg), "%s: %s line %d: %s", fix, path, lineno, err.c_str());
      error->all(FLERR, msg);
    }
  }
  fclose(fp);
}

// Parses [units si|process] and the program keywords from arg[iarg]; returns the index of the
// first other keyword. `schedule` (may be NULL): the process-time schedule whose stages
// `hold stage K` refers to. `temperature`: the program is a temperature (else a pressure).
inline int parse_program(LAMMPS_NS::Error *error, const char *fix, int iarg, int narg, char **arg,
                         SinterLaw::PiecewiseLinearProgram &program, bool temperature,
                         const SinterLaw::PiecewiseLinearProgram *schedule = NULL)
{
  ProgramUnits u = si_units(temperature ? "K" : "Pa");
  if (iarg < narg && strcmp(arg[iarg], "units") == 0) {
    if (iarg + 1 >= narg) raise_if(error, fix, "units needs si or process");
    if (strcmp(arg[iarg + 1], "process") == 0) u = process_units(temperature);
    else if (strcmp(arg[iarg + 1], "si") != 0)
      raise_if(error, fix, std::string("units must be si or process, got '") + arg[iarg + 1] + "'");
    iarg += 2;
  }
  const double rate_unit = u.scale / u.time_unit;
  bool started = false;
  while (iarg < narg) {
    const char *kw = arg[iarg];
    if (strcmp(kw, "start") == 0 && iarg + 1 < narg && !started) {
      raise_if(error, fix, program.start(u.scale * parse_number(error, fix, arg[iarg + 1], "start") + u.offset));
      iarg += 2;
    } else if (strcmp(kw, "file") == 0 && iarg + 1 < narg && !started) {
      read_program_file(error, fix, arg[iarg + 1], u, program);
      iarg += 2;
    } else if (strcmp(kw, "ramp") == 0 && iarg + 3 < narg && started) {
      const double x = u.scale * parse_number(error, fix, arg[iarg + 1], "ramp") + u.offset;
      const double v = parse_number(error, fix, arg[iarg + 3], arg[iarg + 2]);
      if (strcmp(arg[iarg + 2], "rate") == 0) raise_if(error, fix, program.ramp_rate(x, rate_unit * v));
      else if (strcmp(arg[iarg + 2], "time") == 0) raise_if(error, fix, program.ramp_time(x, u.time_unit * v));
      else raise_if(error, fix, "ramp VALUE needs 'rate R' or 'time t'");
      iarg += 4;
    } else if (strcmp(kw, "hold") == 0 && iarg + 2 < narg && started && strcmp(arg[iarg + 1], "stage") == 0) {
      if (!schedule) raise_if(error, fix, "hold stage K needs a schedule to follow (clock ID)");
      const double k = parse_number(error, fix, arg[iarg + 2], "hold stage");
      if (k != std::floor(k) || k < 2 || k > schedule->n_segments()) {
        char msg[200];
        snprintf(msg, sizeof(msg), "hold stage K: K must be a later stage of the schedule (2..N, N = %d stages), got %g",
                 schedule->n_segments(), k);
        raise_if(error, fix, msg);
      }
      raise_if(error, fix, program.hold(schedule->segment_start_time(static_cast<int>(k)) - program.end_time()));
      iarg += 3;
    } else if (strcmp(kw, "hold") == 0 && iarg + 1 < narg && started) {
      raise_if(error, fix, program.hold(u.time_unit * parse_number(error, fix, arg[iarg + 1], "hold")));
      iarg += 2;
    } else if (!started) {
      raise_if(error, fix, "the program must begin with 'start VALUE' or 'file PATH'");
    } else {
      break;
    }
    started = true;
  }
  if (!started) raise_if(error, fix, "empty program: give 'start VALUE' and segments, or 'file PATH'");
  raise_if(error, fix, program.finish());
  return iarg;
}

// Restart state of a program-following fix: program time, a fingerprint of the program, then
// `nextra` values of the fix's own state (e.g. the press servo's integral term).
const int PROGRAM_STATE_SIZE = 3;

inline void write_program_state(FILE *fp, int me, const SinterLaw::ProgramClock &clock,
                                const SinterLaw::PiecewiseLinearProgram &program,
                                const double *extra = NULL, int nextra = 0)
{
  std::vector<double> list;
  list.push_back(clock.t);
  list.push_back(static_cast<double>(program.n_segments()));
  list.push_back(program.end_time());
  for (int k = 0; k < nextra; ++k) list.push_back(extra[k]);
  if (me == 0) {
    const int size = static_cast<int>(list.size() * sizeof(double));
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(&list[0], sizeof(double), list.size(), fp);
  }
}

inline void read_program_state(LAMMPS_NS::Error *error, const char *fix, const char *buf,
                               SinterLaw::ProgramClock &clock, const SinterLaw::PiecewiseLinearProgram &program,
                               double *extra = NULL, int nextra = 0)
{
  const double *list = reinterpret_cast<const double *>(buf);
  clock.t = list[0];
  for (int k = 0; k < nextra; ++k) extra[k] = list[PROGRAM_STATE_SIZE + k];
  if (static_cast<int>(list[1]) != program.n_segments() || list[2] != program.end_time())
    error->warning(FLERR, (std::string(fix) + ": the program differs from the one in the restart file; "
                           "continuing the new program at the saved program time").c_str());
}

} // namespace LIGGGHTS_SINTER

#endif
