# Sourced by the GPU scripts: unpacks the runtime bundle given as $1 (a .tar.xz from
# shared/tools/bundle-runtime --with-mpi) and puts its binaries and libraries in the environment.
out=${OUT:-/tmp/out}
mkdir -p "$out" /tmp/odeatlas-bundle
tar -xJf "$1" -C /tmp/odeatlas-bundle
. "$(ls -d /tmp/odeatlas-bundle/*/ | head -1)/env.sh"
export PMIX_MCA_pcompress_base_silence_warning=1 OMPI_MCA_rmaps_base_oversubscribe=1
