// A dataset file laid out as csro writes it, except that every array is chunked with a huge
// extent and no chunk written: a few KiB on disk, 2^31 rows declared.
#include <hdf5.h>
#include <string.h>
#include <stdlib.h>
static void iattr(hid_t f, const char* n, int v) {
  hid_t s = H5Screate(H5S_SCALAR), a = H5Acreate2(f, n, H5T_STD_I32LE, s, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_INT, &v); H5Aclose(a); H5Sclose(s);
}
static void sattr(hid_t f, const char* n, const char* v) {
  hid_t t = H5Tcopy(H5T_C_S1); H5Tset_size(t, H5T_VARIABLE);
  hid_t s = H5Screate(H5S_SCALAR), a = H5Acreate2(f, n, t, s, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, t, &v); H5Aclose(a); H5Sclose(s); H5Tclose(t);
}
static void key(hid_t f, const char* n, hid_t type, int rank, hsize_t rows, hsize_t width) {
  hsize_t dims[2] = {rows, width}, maxd[2] = {H5S_UNLIMITED, width}, chunk[2] = {16, width};
  hid_t s = H5Screate_simple(rank, dims, maxd), p = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_chunk(p, rank, chunk);
  hid_t d = H5Dcreate2(f, n, type, s, H5P_DEFAULT, p, H5P_DEFAULT);
  H5Dclose(d); H5Pclose(p); H5Sclose(s);
}
int main(int argc, char** argv) {
  hsize_t rows = (hsize_t)1 << 31;
  hid_t f = H5Fcreate(argv[1], H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  key(f, "observations", H5T_IEEE_F32LE, 2, rows, 2);
  key(f, "actions", H5T_IEEE_F32LE, 2, rows, 2);
  key(f, "rewards", H5T_IEEE_F32LE, 1, rows, 1);
  key(f, "next_observations", H5T_IEEE_F32LE, 2, rows, 2);
  key(f, "terminals", H5T_STD_U8LE, 1, rows, 1);
  key(f, "timeouts", H5T_STD_U8LE, 1, rows, 1);
  key(f, "behavior_step", H5T_STD_I32LE, 1, rows, 1);
  iattr(f, "format_version", atoi(argv[2]));
  sattr(f, "env_name", "point_robot");
  iattr(f, "task_index", 0);
  { hsize_t n = 2; float g[2] = {1, 0}; hid_t s = H5Screate_simple(1, &n, NULL);
    hid_t a = H5Acreate2(f, "task_params", H5T_IEEE_F32LE, s, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_FLOAT, g); H5Aclose(a); H5Sclose(s); }
  iattr(f, "obs_dim", 2);
  iattr(f, "act_dim", 2);
  sattr(f, "config_hash", "0000000000000000");
  sattr(f, "checksum", "sha256:0");
  H5Fclose(f);
  return 0;
}
