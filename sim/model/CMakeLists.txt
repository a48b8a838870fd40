# vrg_sim_model: what a recording stores about the simulation: the immutable garment asset (mesh,
# NOCS, labels) and every simulator parameter. Needs nothing but core and JSON.
vrg_add_library(vrg_sim_model SOURCES garment_types.cc garment_asset.cc cloth_sim_options.cc
                PUBLIC vrg_core nlohmann_json::nlohmann_json)
