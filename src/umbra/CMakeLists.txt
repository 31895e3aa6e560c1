# Modules, bottom-up: each may use only those listed before it.
add_subdirectory(util)
add_subdirectory(testing)
add_subdirectory(math)
add_subdirectory(body)
add_subdirectory(camera)
add_subdirectory(io)
add_subdirectory(image)
add_subdirectory(render)
