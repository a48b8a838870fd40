# vrg_zarr: zarr v2 arrays and groups on disk (blosc-compressed chunks, .zarray/.zattrs), read and
# written; the storage of render stores and datasets. blosc stays private.
vrg_add_library(vrg_zarr SOURCES zarr_store.cc
                PUBLIC vrg_core nlohmann_json::nlohmann_json PRIVATE PkgConfig::BLOSC)
