"""Build script of the auv_sil ament_python package."""
from glob import glob

from setuptools import find_packages, setup

package_name = 'auv_sil'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(include=[package_name, package_name + '.*']),
    package_data={package_name: ['py.typed']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/config/presets', glob('config/presets/*.yaml')),
        ('share/' + package_name + '/config/sweeps', glob('config/sweeps/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='AUV stabilisation SIL team',
    maintainer_email='auv-stab-sil@example.com',
    description='Scenario runner, in-process engine, MCAP (rosbag2) recorder, report and replay of the AUV stabilisation SIL bench.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'graph_container = auv_sil.graph.container:main',
            'sil = auv_sil.cli:main',
            'wave_replay_node = auv_sil.graph.wave_replay_node:main',
        ],
    },
)
