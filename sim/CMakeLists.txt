# sim/: four libraries, bottom first: the model a recording stores (model/), garments (garment/),
# the cloth simulator (cloth/) and scripted episodes (episodes/).
add_subdirectory(model)
add_subdirectory(garment)
add_subdirectory(cloth)
add_subdirectory(episodes)
