"""Build script of the auv_recorder ament_python package."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'auv_recorder'

setup(
    name=package_name,
    version='0.2.0',
    packages=find_packages(include=[package_name, package_name + '.*']),
    package_data={package_name: ['py.typed']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='AUV stabilisation SIL team',
    maintainer_email='auv-stab-sil@example.com',
    description=(
        'Vehicle-side MCAP (rosbag2) recorder node and the Foxglove live view of the AUV '
        'stabilisation bench; installs without the simulator, dask or matplotlib.'
    ),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'recorder_node = auv_recorder.recorder_node:main',
            'live_node = auv_recorder.live_node:main',
        ],
    },
)
